# Tests of calib/ (see tests/CMakeLists.txt for mocap_add_test).
mocap_add_test(calib board SOURCES board_test.cc LIBS mocap_calib)
mocap_add_test(calib intrinsic SOURCES intrinsic_test.cc LIBS mocap_calib)
mocap_add_test(calib synth_rig SOURCES synth_rig_test.cc LIBS mocap_calib)
mocap_add_test(calib calib_cli SOURCES calib_cli_test.cc LIBS mocap_calib)
add_dependencies(test_calib_calib_cli mocap-calib)
mocap_add_test(calib extrinsic SOURCES extrinsic_test.cc LIBS mocap_calib)
mocap_add_test(calib rig SOURCES rig_test.cc LIBS mocap_calib)
