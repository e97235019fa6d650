# Tests of formats/ (see tests/CMakeLists.txt for mocap_add_test).
mocap_add_test(formats writers SOURCES writers_test.cc LIBS mocap_common)
mocap_add_test(formats c3d_reader SOURCES c3d_reader_test.cc LIBS mocap_common)
mocap_add_test(formats trc_reader SOURCES trc_reader_test.cc LIBS mocap_common)
mocap_add_test(formats take_reader SOURCES take_reader_test.cc LIBS mocap_common)
mocap_add_test(formats c3d_writer SOURCES c3d_writer_test.cc LIBS mocap_common)
mocap_add_test(formats bvh_writer SOURCES bvh_writer_test.cc LIBS mocap_common)
mocap_add_test(formats bvh_rotational SOURCES bvh_rotational_test.cc LIBS mocap_common)
mocap_add_test(formats motion_analysis SOURCES motion_analysis_test.cc LIBS mocap_common)
