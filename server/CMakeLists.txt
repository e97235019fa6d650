# mocap_server: sessions, frame synchronization, triangulation, recording, rendering.
add_subdirectory(render)

add_library(mocap_server
  server_command.cc
  frame_synchronizer.cc
  reconstruction/centroid_noise.cc
  reconstruction/group_reconstructor.cc
  reconstruction/group_triangulation.cc
  reconstruction/marker_labeller.cc
  reconstruction/marker_labeller_bone_naming.cc
  reconstruction/marker_labeller_merged_support.cc
  reconstruction/marker_labeller_new_markers.cc
  reconstruction/marker_labeller_reacquire.cc
  reconstruction/marker_labeller_rigid_naming.cc
  reconstruction/marker_labeller_swaps.cc
  reconstruction/pair_triangulations.cc
  reconstruction/merged_blobs.cc
  mocap_server.cc
  pipeline.cc
  server_stats.cc
  session.cc
  take_recorder.cc
  take/journal_file.cc
  take/journal_format.cc
  take/journal_records.cc
  take/journal_scan.cc
  take/take_folder.cc
  export/export_command.cc
  export/backward_fill.cc
  export/filters.cc
  export/gap_bridge.cc
  export/take_export.cc
  export/take_passes.cc
)
target_link_libraries(mocap_server PUBLIC mocap_common mocap_render nlohmann_json::nlohmann_json)

add_executable(mocap-server main.cpp)
target_link_libraries(mocap-server PRIVATE mocap_server)

add_executable(mocap-export export_main.cpp render/export_snapshot.cc)
target_link_libraries(mocap-export PRIVATE mocap_server)
