target_sources(mocap_common PRIVATE triangulation.cc)
