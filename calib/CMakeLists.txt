# mocap_calib: chessboard calibration, rig refinement, imports and reports.
add_library(mocap_calib
  calib_command.cc
)
target_link_libraries(mocap_calib PUBLIC mocap_common)

add_executable(mocap-calib main.cpp)
target_link_libraries(mocap-calib PRIVATE mocap_calib)
