# Tests of server/ (see tests/CMakeLists.txt for mocap_add_test).
mocap_add_test(server frame_synchronizer SOURCES frame_synchronizer_test.cc LIBS mocap_server)
mocap_add_test(server loopback SOURCES loopback_test.cc LIBS mocap_server mocap_client)
mocap_add_test(server render_scene SOURCES render_scene_test.cc LIBS mocap_render)
mocap_add_test(server render_offscreen SOURCES render_offscreen_test.cc LIBS mocap_render)
mocap_add_test(server take_journal SOURCES take_journal_test.cc LIBS mocap_server)
mocap_add_test(server render_window SOURCES render_window_test.cc LIBS mocap_render)
mocap_add_test(server render_display SOURCES render_display_test.cc LIBS mocap_render)
mocap_add_test(server take_recorder SOURCES take_recorder_test.cc LIBS mocap_server)
