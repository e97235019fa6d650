mocap_add_test(studio evaluation SOURCES evaluation_test.cc LIBS mocap_studio)
