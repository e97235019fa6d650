# Google Benchmark binaries, in build/bin (bench/README.md says how to run them).
# mocap-bench-tracker: tracker, detector, OpenCV contenders and the memory floor (engineer B2).
add_executable(mocap-bench-tracker tracker_bench.cc)
target_link_libraries(mocap-bench-tracker PRIVATE mocap_client benchmark::benchmark)
# mocap-bench-protocol: codec throughput and loopback Frame2D -> 3D latency (engineer A).
add_executable(mocap-bench-protocol protocol_bench.cc)
target_include_directories(mocap-bench-protocol PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mocap-bench-protocol PRIVATE mocap_server mocap_client benchmark::benchmark)
