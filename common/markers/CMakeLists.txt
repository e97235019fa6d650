target_sources(mocap_common PRIVATE marker_set.cc)
