# Tests of formats/ (see tests/CMakeLists.txt for mocap_add_test).
