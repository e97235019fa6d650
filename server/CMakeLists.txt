# mocap_server: sessions, frame synchronization, triangulation, recording, rendering.
add_subdirectory(render)

add_library(mocap_server
  server_command.cc
  frame_synchronizer.cc
  group_triangulation.cc
  mocap_server.cc
  pipeline.cc
  server_stats.cc
  session.cc
  take_recorder.cc
)
target_link_libraries(mocap_server PUBLIC mocap_common nlohmann_json::nlohmann_json)

add_executable(mocap-server main.cpp)
target_link_libraries(mocap-server PRIVATE mocap_server)
