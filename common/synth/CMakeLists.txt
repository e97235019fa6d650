target_sources(mocap_common PRIVATE synthetic_view.cc)
