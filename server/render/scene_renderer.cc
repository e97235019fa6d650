#include "server/render/scene_renderer.h"

#include <algorithm>
#include <cmath>

namespace mocap {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr Rgba kBackground{26, 28, 34, 255};
constexpr Rgba kLetterbox{10, 10, 12, 255};
constexpr Rgba kGridMinor{58, 62, 72, 255};
constexpr Rgba kGridMajor{92, 98, 114, 255};
constexpr Rgba kAxisX{235, 70, 70, 255}, kAxisY{80, 205, 95, 255}, kAxisZ{85, 135, 245, 255};
constexpr Rgba kFrustum{235, 200, 80, 255};
constexpr Rgba kBone{225, 225, 235, 255};
constexpr Rgba kTracked{60, 230, 120, 255}, kLowQuality{255, 60, 60, 255};
constexpr Rgba kPredicted{255, 165, 30, 255};
constexpr Rgba kOutline{0, 0, 0, 255};
constexpr Rgba kText{240, 240, 245, 255};

Rgba StateColour(MarkerState state) {
  switch (state) {
    case MarkerState::kTracked: return kTracked;
    case MarkerState::kLowQuality: return kLowQuality;
    case MarkerState::kPredicted: return kPredicted;
  }
  return kTracked;
}

double GridHalfSizeM(const Scene& scene) {
  double extent = 0;
  for (const auto& m : scene.markers) {
    if (m) extent = std::max(extent, m->position_m.head<2>().cwiseAbs().maxCoeff());
  }
  for (const SceneCamera& c : scene.cameras) {
    extent = std::max(extent, c.camera_m.CenterInWorld().head<2>().cwiseAbs().maxCoeff());
  }
  return std::clamp(std::ceil(extent) + 1.0, 3.0, 20.0);
}

}  // namespace

struct SceneRenderer::Frame {
  Projector projector;
  ImageToViewport to_viewport;
  double marker_radius_px;
  double ui_scale;
  Eigen::Vector2d Map(const Eigen::Vector2d& pixel) const { return to_viewport(pixel); }
};

Camera ViewCamera(const Scene& scene, const RenderView& view, int width_px, int height_px) {
  if (!view.is_free() && view.camera_index < static_cast<int>(scene.cameras.size())) {
    return scene.cameras[view.camera_index].camera_m;
  }
  return view.orbit.ToCamera(width_px, height_px);
}

ImageToViewport FitImage(const Camera& camera, int width_px, int height_px) {
  ImageToViewport m;
  m.scale = std::min(static_cast<double>(width_px) / camera.image_width,
                     static_cast<double>(height_px) / camera.image_height);
  m.offset_x = 0.5 * (width_px - m.scale * camera.image_width);
  m.offset_y = 0.5 * (height_px - m.scale * camera.image_height);
  return m;
}

void SceneRenderer::Draw(const Scene& scene, const RenderView& view, int width_px, int height_px) {
  const Camera camera = ViewCamera(scene, view, width_px, height_px);
  const ImageToViewport mapping = FitImage(camera, width_px, height_px);
  const double ui_scale = std::clamp(height_px / 720.0, 0.75, 2.5);
  const Frame f{Projector(camera), mapping, std::max(3.0, 4.5 * mapping.scale * camera.image_height / 480.0),
                ui_scale};

  gl_.Viewport(0, 0, width_px, height_px);
  gl_.ClearColor(kLetterbox.r / 255.f, kLetterbox.g / 255.f, kLetterbox.b / 255.f, 1.f);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl_.MatrixMode(GL_PROJECTION);
  gl_.LoadIdentity();
  gl_.Ortho(0, width_px, height_px, 0, -1, 1);
  gl_.MatrixMode(GL_MODELVIEW);
  gl_.LoadIdentity();
  gl_.Disable(GL_DEPTH_TEST);
  gl_.Disable(GL_TEXTURE_2D);
  gl_.Enable(GL_BLEND);
  gl_.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  gl_.Enable(GL_LINE_SMOOTH);

  // The camera's image area (the whole viewport for the free view).
  const Eigen::Vector2d tl = mapping(Eigen::Vector2d(-0.5, -0.5));
  const Eigen::Vector2d br = mapping(Eigen::Vector2d(camera.image_width - 0.5, camera.image_height - 0.5));
  gl_.Color4ub(kBackground.r, kBackground.g, kBackground.b, 255);
  gl_.Begin(GL_QUADS);
  gl_.Vertex2d(tl.x(), tl.y());
  gl_.Vertex2d(br.x(), tl.y());
  gl_.Vertex2d(br.x(), br.y());
  gl_.Vertex2d(tl.x(), br.y());
  gl_.End();

  overlay_.Reset(width_px, height_px, ui_scale);
  DrawGrid(f, scene);
  DrawCameras(f, scene, view.camera_index);
  DrawBones(f, scene);
  DrawMarkers(f, scene);
  DrawHud(f, scene, ViewName(view, scene.cameras));
  DrawOverlay(overlay_);
  gl_.Disable(GL_LINE_SMOOTH);
}

void SceneRenderer::Polyline(const Frame& f, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             Rgba colour, float width_px) {
  gl_.LineWidth(width_px);
  gl_.Color4ub(colour.r, colour.g, colour.b, colour.a);
  for (const auto& line : f.projector.Segment(a, b)) {
    gl_.Begin(GL_LINE_STRIP);
    for (const Eigen::Vector2d& p : line) {
      const Eigen::Vector2d v = f.Map(p);
      gl_.Vertex2d(v.x(), v.y());
    }
    gl_.End();
  }
}

void SceneRenderer::DrawGrid(const Frame& f, const Scene& scene) {
  const double half = GridHalfSizeM(scene);
  const float w = static_cast<float>(std::max(1.0, f.ui_scale));
  for (double x = -half; x <= half + 1e-9; x += 0.5) {
    const bool major = std::abs(std::remainder(x, 1.0)) < 1e-9;
    const Rgba c = major ? kGridMajor : kGridMinor;
    Polyline(f, {x, -half, 0}, {x, half, 0}, c, w);
    Polyline(f, {-half, x, 0}, {half, x, 0}, c, w);
  }
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  Polyline(f, o, Eigen::Vector3d::UnitX(), kAxisX, 3 * w);
  Polyline(f, o, Eigen::Vector3d::UnitY(), kAxisY, 3 * w);
  Polyline(f, o, Eigen::Vector3d::UnitZ(), kAxisZ, 3 * w);
}

void SceneRenderer::DrawCameras(const Frame& f, const Scene& scene, int viewed_camera) {
  const float w = static_cast<float>(1.5 * std::max(1.0, f.ui_scale));
  for (int i = 0; i < static_cast<int>(scene.cameras.size()); ++i) {
    if (i == viewed_camera) continue;
    const Camera& c = scene.cameras[i].camera_m;
    const Eigen::Vector3d apex = c.CenterInWorld();
    const Eigen::Matrix3d world_from_cam = c.rotation_cam_from_world.transpose();
    const double depth_m = 0.35;
    std::vector<Eigen::Vector3d> corners;
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(c.image_width - 1, 0),
                                     Eigen::Vector2d(c.image_width - 1, c.image_height - 1),
                                     Eigen::Vector2d(0, c.image_height - 1)}) {
      const Eigen::Vector2d n = c.NormalizedFromPixel(px).value_or(
          Eigen::Vector2d((px.x() - c.intrinsics.cx) / c.intrinsics.fx,
                          (px.y() - c.intrinsics.cy) / c.intrinsics.fy));
      corners.push_back(apex + world_from_cam * (depth_m * Eigen::Vector3d(n.x(), n.y(), 1)));
    }
    for (int k = 0; k < 4; ++k) {
      Polyline(f, apex, corners[k], kFrustum, w);
      Polyline(f, corners[k], corners[(k + 1) % 4], kFrustum, w);
    }
    if (const auto p = f.projector.Point(apex)) {
      overlay_.Text(f.Map(*p) + Eigen::Vector2d(6, -6) * f.ui_scale, scene.cameras[i].name,
                    kFrustum, 0.9);
    }
  }
}

void SceneRenderer::DrawBones(const Frame& f, const Scene& scene) {
  const float w = static_cast<float>(2.5 * std::max(1.0, f.ui_scale));
  const int n = static_cast<int>(scene.markers.size());
  for (const Bone& bone : scene.bones) {
    if (bone.from < 0 || bone.to < 0 || bone.from >= n || bone.to >= n) continue;
    const auto& a = scene.markers[bone.from];
    const auto& b = scene.markers[bone.to];
    if (!a || !b) continue;
    Rgba c = kBone;
    if (a->state == MarkerState::kPredicted || b->state == MarkerState::kPredicted) c.a = 110;
    Polyline(f, a->position_m, b->position_m, c, w);
  }
}

void SceneRenderer::Disc(const Eigen::Vector2d& centre, double radius, Rgba fill, Rgba outline,
                         bool hollow) {
  constexpr int kSegments = 24;
  if (!hollow) {
    gl_.Color4ub(fill.r, fill.g, fill.b, fill.a);
    gl_.Begin(GL_TRIANGLE_FAN);
    gl_.Vertex2d(centre.x(), centre.y());
    for (int k = 0; k <= kSegments; ++k) {
      const double t = 2 * kPi * k / kSegments;
      gl_.Vertex2d(centre.x() + radius * std::cos(t), centre.y() + radius * std::sin(t));
    }
    gl_.End();
  }
  const Rgba ring = hollow ? fill : outline;
  gl_.LineWidth(hollow ? 2.0f : 1.0f);
  gl_.Color4ub(ring.r, ring.g, ring.b, ring.a);
  gl_.Begin(GL_LINE_LOOP);
  for (int k = 0; k < kSegments; ++k) {
    const double t = 2 * kPi * k / kSegments;
    gl_.Vertex2d(centre.x() + radius * std::cos(t), centre.y() + radius * std::sin(t));
  }
  gl_.End();
}

void SceneRenderer::DrawMarkers(const Frame& f, const Scene& scene) {
  const bool names = scene.show_names || scene.hud.init_mode;
  for (size_t i = 0; i < scene.markers.size(); ++i) {
    const auto& m = scene.markers[i];
    if (!m) continue;
    const auto pixel = f.projector.Point(m->position_m);
    if (!pixel) continue;
    const Eigen::Vector2d centre = f.Map(*pixel);
    const Rgba colour = StateColour(m->state);
    Disc(centre, f.marker_radius_px, colour, kOutline, m->state == MarkerState::kPredicted);
    if (names && i < scene.marker_names.size()) {
      overlay_.Text(centre + Eigen::Vector2d(f.marker_radius_px + 2, -f.marker_radius_px),
                    scene.marker_names[i], kText, 0.75);
    }
  }
}

void SceneRenderer::DrawHud(const Frame& f, const Scene& scene, const std::string& view_name) {
  for (const auto& [axis, label, colour] :
       {std::tuple{Eigen::Vector3d(1.08, 0, 0), "X", kAxisX},
        std::tuple{Eigen::Vector3d(0, 1.08, 0), "Y", kAxisY},
        std::tuple{Eigen::Vector3d(0, 0, 1.08), "Z", kAxisZ}}) {
    if (const auto p = f.projector.Point(axis)) overlay_.Text(f.Map(*p), label, colour, 0.9);
  }
  HudInfo hud = scene.hud;
  hud.view_name = view_name;
  overlay_.TopBar(FormatHud(hud), kText);
  const double s = f.ui_scale;
  overlay_.Panel(Eigen::Vector2d(8 * s, overlay_.height() - 30 * s),
                 {"green tracked  orange gap  red high reproj.  grid 0.5 m"}, kText, 0.8);
  if (scene.show_help) {
    overlay_.Panel(Eigen::Vector2d(20 * s, 50 * s), HelpLines(), kText);
  }
}

void SceneRenderer::DrawOverlay(const TextOverlay& overlay) {
  const cv::Mat& rgba = overlay.rgba();
  if (texture_ == 0) gl_.GenTextures(1, &texture_);
  gl_.Enable(GL_TEXTURE_2D);
  gl_.BindTexture(GL_TEXTURE_2D, texture_);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl_.TexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, rgba.cols, rgba.rows, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 rgba.data);
  gl_.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // premultiplied
  gl_.Color4ub(255, 255, 255, 255);
  const double w = rgba.cols, h = rgba.rows;
  gl_.Begin(GL_QUADS);
  gl_.TexCoord2f(0, 0);
  gl_.Vertex2d(0, 0);
  gl_.TexCoord2f(1, 0);
  gl_.Vertex2d(w, 0);
  gl_.TexCoord2f(1, 1);
  gl_.Vertex2d(w, h);
  gl_.TexCoord2f(0, 1);
  gl_.Vertex2d(0, h);
  gl_.End();
  gl_.Disable(GL_TEXTURE_2D);
  gl_.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
}

void SceneRenderer::Release() {
  if (texture_ != 0) gl_.DeleteTextures(1, &texture_);
  texture_ = 0;
}

}  // namespace mocap
