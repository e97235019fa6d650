# mocap_render: the scene renderer (one legacy-OpenGL drawing path) with its two back-ends,
# OSMesa off-screen (offscreen_renderer.cc) and GLFW window (live_window.cc), kept in separate
# translation units. GL entry points are loaded per context (gl_api.h), so neither libGL nor
# libOSMesa has to come first in link order; GLFW loads libGL itself at run time.
add_library(mocap_render
  gl_api.cc
  live_window.cc
  offscreen_renderer.cc
  projector.cc
  scene.cc
  scene_renderer.cc
  server_display.cc
  snapshot.cc
  text_overlay.cc
  view.cc
  viewer_state.cc
)
target_link_libraries(mocap_render PUBLIC mocap_common mocap_opencv PkgConfig::OSMESA PkgConfig::GLFW3)
