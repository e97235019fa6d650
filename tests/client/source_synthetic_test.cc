#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "client/source/synthetic_source.h"
#include "common/formats/take_reader.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

const std::string kTake = MOCAP_SOURCE_DIR "/data/takes/07_01.c3d";
const std::string kTrc = MOCAP_SOURCE_DIR "/data/takes/markers_walk.trc";

// Looks at the CMU walk from the side (-Y), 5.5 m away: the whole walk is in view.
Camera SideCamera(Distortion distortion = {}) {
  return testing::LookAtCamera({0.3, -5.5, 1.2}, {0.3, 0.6, 0.9}, 500, distortion);
}

std::unique_ptr<SyntheticSource> OpenSynth(const std::string& query, const Camera& camera,
                                           const std::string& take = kTake) {
  auto uri = ParseSourceUri("synth:" + take + query);
  EXPECT_TRUE(uri.ok()) << uri.error();
  auto source = SyntheticSource::Open(*uri, camera);
  EXPECT_TRUE(source.ok()) << source.error();
  return source.ok() ? std::move(source).value() : nullptr;
}

// Intensity-weighted centroid of the square window of half-size `half` around `centre`.
Eigen::Vector2d WindowCentroid(const cv::Mat& image, const Eigen::Vector2d& centre, int half) {
  double sum = 0, sx = 0, sy = 0;
  const int c0 = static_cast<int>(std::lround(centre.x())),
            r0 = static_cast<int>(std::lround(centre.y()));
  for (int r = r0 - half; r <= r0 + half; ++r) {
    for (int c = c0 - half; c <= c0 + half; ++c) {
      const double v = image.at<uchar>(r, c);
      sum += v, sx += v * c, sy += v * r;
    }
  }
  return {sx / sum, sy / sum};
}

// Markers drawn fully inside the image and far enough from every other drawn marker that a
// window around each holds only its own disc.
std::vector<int> IsolatedMarkers(const std::vector<SyntheticMarkerView>& views, int width,
                                 int height, int* half_window) {
  double max_radius = 0;
  for (const auto& v : views) max_radius = std::max(max_radius, v.drawn ? v.radius_px : 0.0);
  *half_window = static_cast<int>(std::ceil(max_radius)) + 2;
  std::vector<int> isolated;
  for (size_t i = 0; i < views.size(); ++i) {
    if (!views[i].drawn) continue;
    const Eigen::Vector2d& p = views[i].drawn_pixel;
    if (p.x() < *half_window + 1 || p.y() < *half_window + 1 || p.x() > width - *half_window - 2 ||
        p.y() > height - *half_window - 2) {
      continue;
    }
    bool alone = true;
    for (size_t j = 0; j < views.size() && alone; ++j) {
      if (j != i && views[j].drawn &&
          (views[j].drawn_pixel - p).cwiseAbs().maxCoeff() < 2 * *half_window + 2) {
        alone = false;
      }
    }
    if (alone) isolated.push_back(static_cast<int>(i));
  }
  return isolated;
}

TEST(SyntheticSource, CleanDiscCentroidsMatchTrueProjection) {
  Distortion lens;
  lens.k1 = -0.12, lens.k2 = 0.03, lens.p1 = 0.001;
  const auto source = OpenSynth("", SideCamera(lens));
  ASSERT_NE(source, nullptr);
  int checked = 0;
  double worst = 0;
  for (int frame = 0; frame < source->frame_count(); frame += 8) {
    const std::vector<SyntheticMarkerView> truth = source->Truth(frame);
    const cv::Mat image = source->Render(frame);
    int half = 0;
    for (const int m : IsolatedMarkers(truth, image.cols, image.rows, &half)) {
      EXPECT_EQ(truth[m].drawn_pixel, truth[m].true_pixel);  // noise 0
      const double error =
          (WindowCentroid(image, truth[m].true_pixel, half) - truth[m].true_pixel).norm();
      worst = std::max(worst, error);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_LT(worst, 0.05);
  std::printf("clean disc centroid: %d isolated markers, worst error %.4f px\n", checked, worst);
}

TEST(SyntheticSource, MarkerRadiusIsProjectedSphere) {
  const Camera camera = SideCamera();
  const auto source = OpenSynth("?marker_mm=40", camera);
  ASSERT_NE(source, nullptr);
  const std::vector<SyntheticMarkerView> truth = source->Truth(0);
  const auto& world = source->take_in_world_m().positions[0];
  for (size_t m = 0; m < truth.size(); ++m) {
    const double depth = camera.PointInCam(world[m]).z();
    EXPECT_NEAR(truth[m].radius_px, 500 * 0.020 / depth, 1e-9);
    EXPECT_NEAR(truth[m].radius_px, 1.8, 0.3);  // ~5.5 m away
  }
}

TEST(SyntheticSource, ReadsEveryFrameInOrderThenEnds) {
  const auto source = OpenSynth("", SideCamera());
  ASSERT_NE(source, nullptr);
  EXPECT_EQ(source->width(), 640);
  EXPECT_EQ(source->height(), 480);
  EXPECT_DOUBLE_EQ(source->frame_rate_hz(), 120);
  ASSERT_EQ(source->MarkerNames().size(), 41u);
  EXPECT_EQ(source->MarkerNames()[0], "LFIN");
  Frame frame;
  std::string error;
  int64_t last_t_ns = 0;
  for (int i = 0; i < 316; ++i) {
    ASSERT_EQ(source->Read(&frame, &error), ReadResult::kFrame) << i;
    EXPECT_EQ(frame.sequence, static_cast<uint64_t>(i));
    EXPECT_GE(frame.capture_t_ns, last_t_ns);
    last_t_ns = frame.capture_t_ns;
    ASSERT_EQ(frame.image.type(), CV_8UC1);
    if (i == 200) {
      EXPECT_EQ(cv::norm(frame.image, source->Render(200), cv::NORM_INF), 0);
      EXPECT_EQ(source->LastTruth().size(), 41u);
    }
  }
  EXPECT_EQ(source->Read(&frame, &error), ReadResult::kEnd);
}

TEST(SyntheticSource, TrueInitialMarkersAreFirstFrameProjections) {
  const Camera camera = SideCamera();
  const auto source = OpenSynth("?dropout=0.5&noise=1", camera);
  ASSERT_NE(source, nullptr);
  const auto initial = source->TrueInitialMarkers();
  ASSERT_TRUE(initial.has_value());
  ASSERT_EQ(initial->size(), 41u);  // every marker is in view, whatever the dropout draw
  const auto& world = source->take_in_world_m().positions[0];
  for (size_t m = 0; m < initial->size(); ++m) {
    EXPECT_EQ((*initial)[m].name, source->MarkerNames()[m]);
    EXPECT_LT(((*initial)[m].pixel - *camera.ProjectToPixel(world[m])).norm(), 1e-9);
  }
}

// The truth of the frame last read: every marker's exact projection, dropped out or not.
TEST(SyntheticSource, TruePixelsAreTheLastFramesProjections) {
  const Camera camera = SideCamera();
  const auto source = OpenSynth("?dropout=0.5&noise=1", camera);
  ASSERT_NE(source, nullptr);
  EXPECT_TRUE(source->TruePixels().empty());  // before the first Read
  Frame frame;
  std::string error;
  for (int f = 0; f < 3; ++f) ASSERT_EQ(source->Read(&frame, &error), ReadResult::kFrame) << error;
  const auto pixels = source->TruePixels();
  ASSERT_EQ(pixels.size(), 41u);
  const auto& world = source->take_in_world_m().positions[2];
  for (size_t m = 0; m < pixels.size(); ++m) {
    ASSERT_TRUE(pixels[m].has_value()) << m;
    EXPECT_LT((*pixels[m] - *camera.ProjectToPixel(world[m])).norm(), 1e-9) << m;
  }
}

TEST(SyntheticSource, DropoutAndNoiseStatistics) {
  const auto source = OpenSynth("?dropout=0.25&noise=0.5&seed=3", SideCamera());
  ASSERT_NE(source, nullptr);
  int projected = 0, dropped = 0;
  double sum_x = 0, sum_y = 0, sum_xx = 0, sum_yy = 0;
  int offsets = 0;
  for (int f = 0; f < source->frame_count(); ++f) {
    for (const SyntheticMarkerView& v : source->Truth(f)) {
      if (v.radius_px <= 0) continue;
      ++projected;
      dropped += v.dropped ? 1 : 0;
      EXPECT_FALSE(v.dropped && v.drawn);
      const Eigen::Vector2d d = v.drawn_pixel - v.true_pixel;
      sum_x += d.x(), sum_y += d.y(), sum_xx += d.x() * d.x(), sum_yy += d.y() * d.y();
      ++offsets;
    }
  }
  ASSERT_EQ(projected, 316 * 41);
  EXPECT_NEAR(static_cast<double>(dropped) / projected, 0.25, 0.015);
  EXPECT_NEAR(sum_x / offsets, 0, 0.02);
  EXPECT_NEAR(sum_y / offsets, 0, 0.02);
  EXPECT_NEAR(std::sqrt(sum_xx / offsets), 0.5, 0.02);
  EXPECT_NEAR(std::sqrt(sum_yy / offsets), 0.5, 0.02);
}

TEST(SyntheticSource, NoisyDiscsAreDrawnAtTheNoisyCentre) {
  const auto source = OpenSynth("?noise=0.7&dropout=0.3", SideCamera());
  ASSERT_NE(source, nullptr);
  int checked = 0;
  for (int frame = 0; frame < source->frame_count(); frame += 20) {
    const std::vector<SyntheticMarkerView> truth = source->Truth(frame);
    const cv::Mat image = source->Render(frame);
    int half = 0;
    for (const int m : IsolatedMarkers(truth, image.cols, image.rows, &half)) {
      EXPECT_LT((WindowCentroid(image, truth[m].drawn_pixel, half) - truth[m].drawn_pixel).norm(),
                0.05);
      ++checked;
    }
  }
  EXPECT_GT(checked, 30);
  const std::vector<SyntheticMarkerView> truth = source->Truth(50);
  const cv::Mat image = source->Render(50);
  // A dropped marker leaves black where it would have been (when no other disc is near).
  for (size_t m = 0; m < truth.size(); ++m) {
    if (!truth[m].dropped) continue;
    bool near_other = false;
    for (size_t j = 0; j < truth.size(); ++j) {
      near_other |=
          j != m && truth[j].drawn && (truth[j].drawn_pixel - truth[m].drawn_pixel).norm() < 8;
    }
    if (near_other) continue;
    const cv::Point p(static_cast<int>(std::lround(truth[m].drawn_pixel.x())),
                      static_cast<int>(std::lround(truth[m].drawn_pixel.y())));
    EXPECT_EQ(image.at<uchar>(p), 0) << source->MarkerNames()[m];
  }
}

TEST(SyntheticSource, DeterministicPerSeed) {
  const Camera camera = SideCamera();
  const auto a = OpenSynth("?noise=0.5&dropout=0.2&pixel_noise=3&seed=9", camera);
  const auto b = OpenSynth("?noise=0.5&dropout=0.2&pixel_noise=3&seed=9", camera);
  const auto c = OpenSynth("?noise=0.5&dropout=0.2&pixel_noise=3&seed=10", camera);
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(cv::norm(a->Render(30), b->Render(30), cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a->Render(30), c->Render(30), cv::NORM_INF), 0);
  // The URI seed is the observation model's seed, as the studio evaluation assumes.
  EXPECT_EQ(a->options().view.seed, 9u);
  SyntheticViewOptions view = a->options().view;
  const auto expected = ObserveSyntheticFrame(camera, a->take_in_world_m().positions[30], 30, view);
  const auto truth = a->Truth(30);
  ASSERT_EQ(truth.size(), expected.size());
  for (size_t m = 0; m < truth.size(); ++m) {
    EXPECT_EQ(truth[m].drawn, expected[m].drawn);
    EXPECT_EQ(truth[m].drawn_pixel, expected[m].drawn_pixel);
  }
}

TEST(SyntheticSource, FramesOptionPlaysASlice) {
  const auto source = OpenSynth("?frames=12", SideCamera());
  ASSERT_NE(source, nullptr);
  EXPECT_EQ(source->frame_count(), 12);
  Frame frame;
  std::string error;
  for (int i = 0; i < 12; ++i) ASSERT_EQ(source->Read(&frame, &error), ReadResult::kFrame);
  EXPECT_EQ(frame.sequence, 11u);
  EXPECT_EQ(source->Read(&frame, &error), ReadResult::kEnd);
}

TEST(SyntheticSource, BlurAndPixelNoise) {
  const Camera camera = SideCamera();
  const auto clean = OpenSynth("", camera);
  const auto blurred = OpenSynth("?blur=1.0", camera);
  const auto noisy = OpenSynth("?pixel_noise=4", camera);
  ASSERT_TRUE(clean && blurred && noisy);
  const cv::Mat c = clean->Render(10), b = blurred->Render(10), n = noisy->Render(10);
  EXPECT_NEAR(cv::sum(b)[0], cv::sum(c)[0], 0.02 * cv::sum(c)[0]);  // blur keeps the energy
  double max_c, max_b;
  cv::minMaxLoc(c, nullptr, &max_c);
  cv::minMaxLoc(b, nullptr, &max_b);
  EXPECT_LT(max_b, max_c);  // and spreads the peaks
  // Background noise N(0, 4) rounded and clipped at 0: P(N >= 0.5) = 0.45.
  cv::Mat background = c == 0;
  cv::Mat lit = (n > 0) & background;
  const double fraction = cv::countNonZero(lit) / static_cast<double>(cv::countNonZero(background));
  EXPECT_NEAR(fraction, 0.45, 0.02);
}

TEST(SyntheticSource, YUpTrcIsRotatedToZUp) {
  // The OpenSim walk's Y is up: seen from the side it must stand upright (head above feet).
  const Camera camera = testing::LookAtCamera({1.0, -6.0, 1.0}, {1.0, -0.3, 0.9});
  const auto source = OpenSynth("", camera, kTrc);
  ASSERT_NE(source, nullptr);
  const auto take = ReadTakeFile(kTrc);
  ASSERT_TRUE(take.ok());
  const Eigen::Vector3d file_point = take->positions[0][0];  // R.Shoulder, mm, Y up
  const Eigen::Vector3d world(file_point.x() / 1000, -file_point.z() / 1000, file_point.y() / 1000);
  EXPECT_LT((source->take_in_world_m().positions[0][0] - world).norm(), 1e-12);
  const auto truth = source->Truth(0);
  const int shoulder = 0, toe = 40;  // R.Shoulder, L.Toe
  ASSERT_TRUE(truth[shoulder].radius_px > 0 && truth[toe].radius_px > 0);
  EXPECT_LT(truth[shoulder].true_pixel.y() + 100, truth[toe].true_pixel.y());
}

TEST(SyntheticSourceBadInput, Errors) {
  const Camera camera = SideCamera();
  const auto error_of = [&](const std::string& text, const Camera& cam) {
    auto uri = ParseSourceUri(text);
    if (!uri.ok()) return uri.error();
    auto source = SyntheticSource::Open(*uri, cam);
    EXPECT_FALSE(source.ok()) << text;
    return source.ok() ? std::string() : source.error();
  };
  EXPECT_NE(error_of("synth:/nonexistent/walk.c3d", camera)
                .find("source 'synth:/nonexistent/walk.c3d': /nonexistent/walk.c3d: cannot open"),
            std::string::npos);
  EXPECT_NE(error_of("synth:" + kTake + "?nosie=1", camera).find("unknown option 'nosie'"),
            std::string::npos);
  EXPECT_NE(error_of("synth:" + kTake + "?dropout=2", camera).find("dropout='2' is not"),
            std::string::npos);
  EXPECT_NE(error_of("synth:" + kTake + "?noise=abc", camera).find("noise='abc'"),
            std::string::npos);
  Camera no_size = camera;
  no_size.image_width = 0;
  EXPECT_NE(error_of("synth:" + kTake, no_size).find("no image size"), std::string::npos);
}

}  // namespace
}  // namespace mocap
