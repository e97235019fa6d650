# Google Benchmark binaries (see bench/README.md once they exist).
# mocap-bench-protocol: codec throughput and loopback Frame2D -> 3D latency (engineer A).
add_executable(mocap-bench-protocol protocol_bench.cc)
target_include_directories(mocap-bench-protocol PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mocap-bench-protocol PRIVATE mocap_server mocap_client benchmark::benchmark)
