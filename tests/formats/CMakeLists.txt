# Tests of formats/ (see tests/CMakeLists.txt for mocap_add_test).
mocap_add_test(formats writers SOURCES writers_test.cc LIBS mocap_common)
