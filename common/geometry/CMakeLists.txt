target_sources(mocap_common PRIVATE triangulation.cc robust_triangulation.cc)
