target_sources(mocap_common PRIVATE disc_renderer.cc synthetic_view.cc)
