# mocap_calib: chessboard calibration, rig refinement, imports and reports.
# One file per sub-command (cmd_*.cc); the algorithms in their own units so tests use them.
find_package(Ceres REQUIRED)

add_library(mocap_calib
  board.cc
  views.cc
  intrinsic.cc
  intrinsic_report.cc
  report.cc
  rig_summary.cc
  synth_rig.cc
  commands.cc
  extrinsic.cc
  board_render.cc
  rig.cc
  rig_bundle.cc
  cmd_intrinsic.cc
  cmd_extrinsic.cc
  cmd_import_matlab.cc
  cmd_check.cc
  cmd_synth_rig.cc
  rig_report.cc
  cmd_rig.cc
  coverage.cc
  cmd_live.cc
  calib_command.cc
)
target_link_libraries(mocap_calib PUBLIC mocap_common nlohmann_json::nlohmann_json Ceres::ceres)

add_executable(mocap-calib main.cpp)
target_link_libraries(mocap-calib PRIVATE mocap_calib)
