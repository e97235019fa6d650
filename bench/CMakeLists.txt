# Google Benchmark binaries, in build/bin (bench/README.md says how to run them).
# mocap-bench-tracker: tracker, detector, OpenCV contenders and the memory floor (engineer B2).
add_executable(mocap-bench-tracker tracker_bench.cc)
target_link_libraries(mocap-bench-tracker PRIVATE mocap_client benchmark::benchmark)
# mocap-bench-protocol: codec throughput and loopback Frame2D -> 3D latency (engineer A).
add_executable(mocap-bench-protocol protocol_bench.cc handoff_chain.cc)
target_include_directories(mocap-bench-protocol PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mocap-bench-protocol PRIVATE mocap_server mocap_client benchmark::benchmark)
# mocap-bench-load: the load generator of scripts/load (not a Google Benchmark: a real-protocol
# TCP client fleet against a real mocap-server process; engineer C).
add_executable(mocap-bench-load load_clients.cc)
target_include_directories(mocap-bench-load PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mocap-bench-load PRIVATE mocap_common nlohmann_json::nlohmann_json)
# mocap-bench-reconstruction: the server's work per group (DLT, robust triangulation, a whole
# GroupReconstructor pass), without the network.
add_executable(mocap-bench-reconstruction reconstruction_bench.cc)
target_include_directories(mocap-bench-reconstruction PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mocap-bench-reconstruction PRIVATE mocap_server benchmark::benchmark)
