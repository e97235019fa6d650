target_sources(mocap_common PRIVATE cli.cc atomic_file.cc yaml_guard.cc)
