mocap_add_test(studio evaluation SOURCES evaluation_test.cc LIBS mocap_studio)
mocap_add_test(studio report SOURCES report_test.cc LIBS mocap_studio)
mocap_add_test(studio marker_pose SOURCES marker_pose_test.cc LIBS mocap_studio)
mocap_add_test(studio demo_e2e SOURCES demo_e2e_test.cc LIBS nlohmann_json::nlohmann_json
  LABELS e2e)
add_dependencies(test_studio_demo_e2e mocap-server mocap-client mocap-calib mocap-studio)
