# mocap_studio: the synthetic studio's evaluation (ground truth vs reconstruction) and reports.
add_library(mocap_studio evaluation.cc marker_pose.cc report.cc studio_command.cc)
target_link_libraries(mocap_studio PUBLIC mocap_common nlohmann_json::nlohmann_json)

add_executable(mocap-studio main.cpp)
target_link_libraries(mocap-studio PRIVATE mocap_studio)
