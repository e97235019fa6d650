#include "client/source/source_uri.h"

#include <gtest/gtest.h>

#include "client/source/frame_source.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

TEST(ParseSourceUri, SchemeTargetAndQuery) {
  const auto uri = ParseSourceUri("synth:data/takes/07_01.c3d?noise=0.2&dropout=0.1");
  ASSERT_TRUE(uri.ok()) << uri.error();
  EXPECT_EQ(uri->scheme, "synth");
  EXPECT_EQ(uri->target, "data/takes/07_01.c3d");
  EXPECT_EQ(uri->query.at("noise"), "0.2");
  EXPECT_EQ(uri->query.at("dropout"), "0.1");
  EXPECT_NEAR(*QueryNumber(*uri, "noise", 0, 0, 10), 0.2, 1e-12);
  EXPECT_EQ(*QueryNumber(*uri, "seed", 7, 0, 10), 7);
  EXPECT_TRUE(CheckQueryKeys(*uri, {"noise", "dropout"}).ok());
  EXPECT_FALSE(CheckQueryKeys(*uri, {"noise"}).ok());
  const auto plain = ParseSourceUri("images:dir/%04d.png");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->target, "dir/%04d.png");
  EXPECT_TRUE(plain->query.empty());
}

TEST(ParseSourceUri, Errors) {
  EXPECT_NE(ParseSourceUri("take.c3d").error().find("expected SCHEME:TARGET"), std::string::npos);
  EXPECT_NE(ParseSourceUri("synth:").error().find("nothing after 'synth:'"), std::string::npos);
  EXPECT_NE(ParseSourceUri("synth:a.c3d?noise").error().find("'noise' is not key=value"),
            std::string::npos);
  EXPECT_NE(ParseSourceUri("synth:a.c3d?seed=1&seed=2").error().find("'seed' given twice"),
            std::string::npos);
}

TEST(OpenFrameSource, UnknownSchemeNamesTheUri) {
  const auto source =
      OpenFrameSource("rtsp://camera/1", testing::LookAtCamera({0, -5, 1}, {0, 0, 1}));
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error(),
            "source 'rtsp://camera/1': unknown scheme 'rtsp' (expected synth:, video:, images: or "
            "v4l2:)");
}

TEST(OpenFrameSource, SynthThroughTheFactory) {
  const auto source = OpenFrameSource("synth:" MOCAP_SOURCE_DIR "/data/takes/07_01.c3d?seed=2",
                                      testing::LookAtCamera({0.3, -5.5, 1.2}, {0.3, 0.6, 0.9}));
  ASSERT_TRUE(source.ok()) << source.error();
  EXPECT_EQ((*source)->MarkerNames().size(), 41u);
  EXPECT_TRUE((*source)->TrueInitialMarkers().has_value());
  EXPECT_DOUBLE_EQ((*source)->frame_rate_hz(), 120);
}

}  // namespace
}  // namespace mocap
