# Tests of calib/ (see tests/CMakeLists.txt for mocap_add_test).
