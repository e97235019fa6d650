# Tests of client/ (see tests/CMakeLists.txt for mocap_add_test).
