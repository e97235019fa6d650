target_sources(mocap_common PRIVATE camera.cc camera_io.cc matlab_extrinsic.cc)
