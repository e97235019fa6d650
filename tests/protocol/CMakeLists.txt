# Tests of protocol/ (see tests/CMakeLists.txt for mocap_add_test).
mocap_add_test(protocol codec SOURCES codec_test.cc LIBS mocap_common)
