// Summaries of a rig calibration (calib/rig.h): human text, JSON, and the PNG report (per-view
// reprojection error bars of every camera, the worst view with detected vs reprojected
// corners, a top view of the camera positions and the board corners).
// Units: px, metres, millimetres as named. Threading: pure. Failure: an Error naming the file.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "calib/rig.h"

namespace mocap::calib {

std::string RigResultText(const RigResult& result);
nlohmann::json RigResultJson(const RigResult& result);
// `worst_image_file`: the image of the worst view, drawn under the corners when readable.
Status WriteRigReportPng(const std::string& path, const RigResult& result, const BoardSpec& board,
                         const std::string& worst_image_file);

}  // namespace mocap::calib
