// The demo's report: the evaluation plus the server's figures, as JSON (report.json, every key
// naming its unit) and as the table printed at the end of scripts/demo.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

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

}  // namespace mocap::studio
