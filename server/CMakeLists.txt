# mocap_server: sessions, frame synchronization, triangulation, recording, rendering.
add_library(mocap_server
  server_command.cc
)
target_link_libraries(mocap_server PUBLIC mocap_common)

add_executable(mocap-server main.cpp)
target_link_libraries(mocap-server PRIVATE mocap_server)
