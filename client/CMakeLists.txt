# mocap_client: frame sources, thresholding, marker tracking, streaming to the server.
add_library(mocap_client
  client_command.cc
  net/server_link.cc
)
target_link_libraries(mocap_client PUBLIC mocap_common)
# Frame sources (engineer B1's unit: client/source/).
target_sources(mocap_client PRIVATE
  source/frame_source.cc
  source/opencv_source.cc
  source/source_uri.cc
  source/synthetic_source.cc
  source/v4l2_source.cc
)
target_link_libraries(mocap_client PRIVATE PkgConfig::LIBV4L2)
# Thresholding, blob detection and the concentric-search tracker (engineer B2: client/tracking/).
target_sources(mocap_client PRIVATE
  tracking/blob.cc
  tracking/blob_detector.cc
  tracking/marker_tracker.cc
  tracking/threshold.cc
)
# The mocap-client process: main loop, init files, streaming, --gui window (engineer B2).
target_sources(mocap_client PRIVATE
  app/client_app.cc
  app/init_file.cc
  app/label_audit.cc
  app/streamer.cc
  gui/init_window.cc
)

# Facial performance capture: colour markers, CamShift, BVH/CSV takes (engineer F: client/face/).
target_sources(mocap_client PRIVATE
  face/face_command.cc
  face/face_input.cc
  face/face_markers.cc
  face/face_take.cc
  face/face_tracker.cc
  face/face_window.cc
  face/head_compensation.cc
  face/one_euro.cc
)

add_executable(mocap-client main.cpp)
target_link_libraries(mocap-client PRIVATE mocap_client)
add_executable(mocap-face face_main.cpp)
target_link_libraries(mocap-face PRIVATE mocap_client)
