# Readers and writers of take files (C3D, TRC, CSV, BVH). One line per unit.
target_sources(mocap_common PRIVATE
  c3d_reader.cc
  take_reader.cc
  trc_reader.cc
  csv_writer.cc
  trc_writer.cc
  c3d_writer.cc
  bvh_writer.cc
  bvh_reader.cc
  motion_analysis.cc
  csv_reader.cc
)
