# Every dependency comes from Debian 12 packages (scripts/setup installs them).
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d highgui video)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBV4L2 REQUIRED IMPORTED_TARGET libv4l2)
if(MOCAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# OpenCV's headers are third-party: keep their warnings out of ours.
add_library(mocap_opencv INTERFACE)
target_include_directories(mocap_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mocap_opencv INTERFACE ${OpenCV_LIBS})
