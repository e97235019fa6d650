# mocap_common: camera model, geometry, file formats, wire protocol, marker sets.
# Depends on Eigen and OpenCV (core, FileStorage) only: no Asio, GLFW, OSMesa or V4L2 here.
# Each sub-folder adds its own sources (target_sources) in its CMakeLists.txt.
add_library(mocap_common)
target_include_directories(mocap_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mocap_common PUBLIC Eigen3::Eigen mocap_opencv Boost::program_options
  Threads::Threads)

add_subdirectory(util)
add_subdirectory(camera)
add_subdirectory(geometry)
add_subdirectory(markers)
add_subdirectory(formats)
add_subdirectory(protocol)
add_subdirectory(synth)
