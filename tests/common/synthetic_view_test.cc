#include "common/synth/synthetic_view.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

TEST(SyntheticView, NoiseFreeIsTheProjection) {
  const Camera cam = testing::LookAtCamera({6, 0, 2}, {0, 0, 1});
  const std::vector<Eigen::Vector3d> markers = {{0, 0, 1}, {0.2, 0.1, 1.5},
                                                MarkerTake::Missing(), {12, 0, 2}};
  const auto views = ObserveSyntheticFrame(cam, markers, 0, {});
  ASSERT_EQ(views.size(), 4u);
  EXPECT_TRUE(views[0].drawn);
  EXPECT_NEAR((views[0].drawn_pixel - Eigen::Vector2d(319.5, 239.5)).norm(), 0, 1e-9);
  EXPECT_TRUE(views[1].drawn);
  EXPECT_FALSE(views[2].drawn);  // missing in the take
  EXPECT_FALSE(views[3].drawn);  // behind the camera
  // 25 mm marker at 6.08 m with f = 500 px: radius ~1.03 px.
  EXPECT_NEAR(views[0].radius_px, 0.5 * 0.025 * 500 / std::hypot(6.0, 1.0), 1e-9);
}

TEST(SyntheticView, NoiseAndDropoutStatisticsAndDeterminism) {
  const Camera cam = testing::LookAtCamera({6, 0, 2}, {0, 0, 1});
  SyntheticViewOptions options;
  options.noise_px = 0.2;
  options.dropout = 0.1;
  options.seed = 7;
  const std::vector<Eigen::Vector3d> markers(50, Eigen::Vector3d(0, 0, 1));
  double sum_sq = 0;
  int offsets = 0, dropped = 0, total = 0;
  for (uint64_t f = 0; f < 400; ++f) {
    const auto views = ObserveSyntheticFrame(cam, markers, f, options);
    const auto again = ObserveSyntheticFrame(cam, markers, f, options);
    for (size_t m = 0; m < views.size(); ++m) {
      ASSERT_EQ(views[m].drawn_pixel, again[m].drawn_pixel);
      ASSERT_EQ(views[m].dropped, again[m].dropped);
      ++total;
      dropped += views[m].dropped;
      const Eigen::Vector2d d = views[m].drawn_pixel - views[m].true_pixel;
      sum_sq += d.squaredNorm();
      offsets += 2;
    }
  }
  EXPECT_NEAR(std::sqrt(sum_sq / offsets), 0.2, 0.01);
  EXPECT_NEAR(static_cast<double>(dropped) / total, 0.1, 0.01);
  options.seed = 8;
  const auto other = ObserveSyntheticFrame(cam, markers, 0, options);
  options.seed = 7;
  EXPECT_NE(other[0].drawn_pixel, ObserveSyntheticFrame(cam, markers, 0, options)[0].drawn_pixel);
}

TEST(SyntheticView, TakeToWorldMetres) {
  MarkerTake take;
  take.marker_names = {"A"};
  take.units = LengthUnit::kMillimetre;
  take.up_axis = UpAxis::kY;
  take.positions = {{{1000, 2000, 3000}}, {MarkerTake::Missing()}};
  const MarkerTake world = TakeToWorldMetres(take);
  EXPECT_EQ(world.units, LengthUnit::kMetre);
  EXPECT_EQ(world.up_axis, UpAxis::kZ);
  EXPECT_NEAR((world.positions[0][0] - Eigen::Vector3d(1, -3, 2)).norm(), 0, 1e-12);
  EXPECT_FALSE(world.IsVisible(1, 0));
}

}  // namespace
}  // namespace mocap
