# Tests of protocol/ (see tests/CMakeLists.txt for mocap_add_test).
