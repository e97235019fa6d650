// The grey level that separates white markers from the dark suit and background.
//
// Fixed (`--threshold T`) or automatic. The automatic level is background + margin, estimated on
// a subsample (every 4th pixel of every 4th row): median m and MAD-based noise sigma s of the
// subsample, level = m + max(6 s, 8), clamped to [8, 250]. Markers cover far less than half of
// the image, so the median is the background. Otsu was rejected: on a sparse image of small bright
// discs it lands near half the marker brightness, which cuts the discs' anti-aliased edges off the
// intensity-weighted centroid and biases it (worst on the 1-3 px discs of the synthetic studio).
//
// A pixel is foreground when grey > level. Threading: pure functions. Failure: none (an empty or
// non-CV_8UC1 image is a contract violation, MOCAP_CHECKed).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

namespace mocap {

struct AutoThresholdOptions {
  int step = 4;             // subsample every `step`-th pixel of every `step`-th row
  double noise_sigmas = 6;  // margin in noise standard deviations
  int min_margin = 8;       // grey levels above the background, at least
  int min_level = 8;
  int max_level = 250;
};

uint8_t AutoThreshold(const cv::Mat& grey, const AutoThresholdOptions& options = {});

}  // namespace mocap
