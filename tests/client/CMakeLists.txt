# Tests of client/ (see tests/CMakeLists.txt for mocap_add_test).
# Tracking (engineer B2: client/tracking/).
mocap_add_test(client tracking_blob SOURCES tracking_blob_test.cc LIBS mocap_client)
mocap_add_test(client tracking_tracker SOURCES tracking_tracker_test.cc LIBS mocap_client)
mocap_add_test(client source_synthetic SOURCES source_synthetic_test.cc LIBS mocap_client)
mocap_add_test(client source_opencv SOURCES source_opencv_test.cc LIBS mocap_client)
mocap_add_test(client source_v4l2 SOURCES source_v4l2_test.cc LIBS mocap_client)
mocap_add_test(client source_uri SOURCES source_uri_test.cc LIBS mocap_client)
mocap_add_test(client source_wrong_points SOURCES source_wrong_points_test.cc LIBS mocap_client)
mocap_add_test(client client_streamer SOURCES client_streamer_test.cc LIBS mocap_client)
mocap_add_test(client client_command SOURCES client_command_test.cc LIBS mocap_client)
add_dependencies(test_client_client_command mocap-client)
# Facial capture (engineer F: client/face/).
mocap_add_test(client face_tracking SOURCES face_tracking_test.cc LIBS mocap_client)
mocap_add_test(client face_command SOURCES face_command_test.cc LIBS mocap_client)
add_dependencies(test_client_face_command mocap-face)
mocap_add_test(client face_smoothing SOURCES face_smoothing_test.cc LIBS mocap_client)
mocap_add_test(client face_blender SOURCES face_blender_test.cc
  LIBS mocap_client nlohmann_json::nlohmann_json LABELS interop)
mocap_add_test(client face_window SOURCES face_window_test.cc LIBS mocap_client)
add_dependencies(test_client_face_window mocap-face)
