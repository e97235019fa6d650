# Tests of calib/ (see tests/CMakeLists.txt for mocap_add_test).
mocap_add_test(calib board SOURCES board_test.cc LIBS mocap_calib)
mocap_add_test(calib intrinsic SOURCES intrinsic_test.cc LIBS mocap_calib)
mocap_add_test(calib synth_rig SOURCES synth_rig_test.cc LIBS mocap_calib)
mocap_add_test(calib calib_cli SOURCES calib_cli_test.cc LIBS mocap_calib)
add_dependencies(test_calib_calib_cli mocap-calib)
mocap_add_test(calib extrinsic SOURCES extrinsic_test.cc LIBS mocap_calib)
mocap_add_test(calib rig SOURCES rig_test.cc LIBS mocap_calib)
# Not a test: the larger rendered-rig measurement quoted in docs/calibration.md.
add_executable(calib_rig_accuracy rig_accuracy_tool.cc)
target_link_libraries(calib_rig_accuracy PRIVATE mocap_calib)
target_include_directories(calib_rig_accuracy PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(calib_rig_accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
mocap_add_test(calib coverage SOURCES coverage_test.cc LIBS mocap_calib)
