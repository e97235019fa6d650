# Readers and writers of take files (C3D, TRC, CSV). One line per unit.
target_sources(mocap_common PRIVATE
  csv_writer.cc
  trc_writer.cc
)
