# Tests of server/ (see tests/CMakeLists.txt for mocap_add_test).
