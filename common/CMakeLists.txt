# mocap_common: camera model, geometry, file formats, wire protocol, marker sets.
# Depends on Eigen and OpenCV (core, FileStorage) only: no Asio, GLFW, OSMesa or V4L2 here.
add_library(mocap_common
  camera/camera.cc
  camera/camera_io.cc
  camera/matlab_extrinsic.cc
  geometry/triangulation.cc
  util/cli.cc
  util/atomic_file.cc
)
target_include_directories(mocap_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mocap_common PUBLIC Eigen3::Eigen mocap_opencv Boost::program_options Threads::Threads)
