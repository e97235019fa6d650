// The demo's report: the evaluation plus the server's figures, as JSON (report.json, every key
// naming its unit) and as the table printed at the end of scripts/demo.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "studio/evaluation.h"

namespace mocap::studio {

struct RunFigures {
  nlohmann::json server_stats;  // the server's --stats JSON (may be empty)
  double wall_time_s = 0;
  int cameras = 0;
  std::string take_path;
};

nlohmann::json ReportJson(const Evaluation& ev, const EvaluationOptions& options,
                          const RunFigures& run);
std::string ReportTable(const nlohmann::json& report);
// lost.csv: one row per lost sample (frame,marker,cameras_drawn,cameras_apart; the cameras as
// space-separated names, frame as the truth's 0-based index), where to look first when a run
// loses markers the cameras saw.
std::string LostSamplesCsv(const Evaluation& ev, const std::vector<std::string>& camera_names);

}  // namespace mocap::studio
