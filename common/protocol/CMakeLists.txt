# Wire protocol: message structs, pure codec (docs/protocol.md).
target_sources(mocap_common PRIVATE
  codec.cc
  payloads.cc
)
