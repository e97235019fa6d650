# Interoperability with real tools (Blender); label "interop". A missing tool is a skip.
mocap_add_test(interop blender_bvh SOURCES blender_bvh_test.cc LIBS mocap_common nlohmann_json::nlohmann_json
  LABELS interop)
