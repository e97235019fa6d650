# Tests of server/ (see tests/CMakeLists.txt for mocap_add_test).
mocap_add_test(server frame_synchronizer SOURCES frame_synchronizer_test.cc LIBS mocap_server)
mocap_add_test(server pipeline SOURCES pipeline_test.cc LIBS mocap_server)
mocap_add_test(server group_reconstructor SOURCES group_reconstructor_test.cc LIBS mocap_server)
mocap_add_test(server merged_blobs SOURCES merged_blobs_test.cc LIBS mocap_server)
mocap_add_test(server loopback SOURCES loopback_test.cc LIBS mocap_server mocap_client)
mocap_add_test(server render_scene SOURCES render_scene_test.cc LIBS mocap_render)
mocap_add_test(server render_offscreen SOURCES render_offscreen_test.cc LIBS mocap_render)
mocap_add_test(server take_journal SOURCES take_journal_test.cc LIBS mocap_server)
mocap_add_test(server render_window SOURCES render_window_test.cc LIBS mocap_render)
mocap_add_test(server render_display SOURCES render_display_test.cc LIBS mocap_render)
mocap_add_test(server take_recorder SOURCES take_recorder_test.cc LIBS mocap_server)
mocap_add_test(server take_kill SOURCES take_kill_test.cc LIBS mocap_server)
add_dependencies(test_server_take_kill mocap-server)
mocap_add_test(server export_filters SOURCES export_filters_test.cc LIBS mocap_server)
mocap_add_test(server backward_fill SOURCES backward_fill_test.cc LIBS mocap_server)
mocap_add_test(server gap_bridge SOURCES gap_bridge_test.cc LIBS mocap_server)
mocap_add_test(server export_cli SOURCES export_cli_test.cc LIBS mocap_server)
add_dependencies(test_server_export_cli mocap-export)
mocap_add_test(server take_control SOURCES take_control_test.cc LIBS mocap_server)
mocap_add_test(server marker_labeller SOURCES marker_labeller_test.cc LIBS mocap_server)
mocap_add_test(server marker_labeller_swaps SOURCES marker_labeller_swaps_test.cc LIBS mocap_server)
mocap_add_test(server marker_labeller_first SOURCES marker_labeller_first_test.cc LIBS mocap_server)
mocap_add_test(server pair_triangulations SOURCES pair_triangulations_test.cc LIBS mocap_server)
# Under ASan, Mesa's GLX driver (dlopen'ed by GLFW, dlclose'd at glfwTerminate) leaves two blocks
# whose allocation stacks point into the unloaded driver, so LSan can neither name nor suppress
# them (tests/reliability/lsan.supp): no leak check for this one test; ASan and UBSan stay on.
set_tests_properties(server/render_window PROPERTIES
  ENVIRONMENT_MODIFICATION "LSAN_OPTIONS=string_append::detect_leaks=0")
