// Summaries of an intrinsic calibration: the human text, the JSON object and the PNG report
// (error bars per view, worst view with detected vs reprojected corners).
// Units: pixels. Threading: pure functions. Failure: the PNG writer returns an Error naming
// the file.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calib/intrinsic.h"

namespace mocap::calib {

std::string IntrinsicSummaryText(const IntrinsicResult& result, size_t images,
                                 const std::vector<std::string>& skipped);
nlohmann::json IntrinsicSummaryJson(const IntrinsicResult& result,
                                    const std::vector<std::string>& skipped);
// The index of the view with the largest RMS.
size_t WorstViewIndex(const IntrinsicResult& result);
// Loads the worst view's image from its file name if it can (a blank canvas otherwise).
Status WriteIntrinsicReportPng(const std::string& path, const IntrinsicResult& result,
                               const std::string& title);

}  // namespace mocap::calib
