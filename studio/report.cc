#include "studio/report.h"

#include <cstdio>
#include <sstream>

namespace mocap::studio {
namespace {

double NumberOr(const nlohmann::json& j, const char* key, double fallback) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

std::string Row(const char* label, const std::string& value) {
  char head[64];
  std::snprintf(head, sizeof(head), "  %-34s ", label);
  return head + value + "\n";
}

std::string Fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, v);
  return text;
}

}  // namespace

nlohmann::json ReportJson(const Evaluation& ev, const EvaluationOptions& options,
                          const RunFigures& run) {
  nlohmann::json j;
  j["take"] = run.take_path;
  j["cameras"] = run.cameras;
  j["marker_diameter_mm"] = 1000 * options.view.marker_diameter_m;
  j["noise_px"] = options.view.noise_px;
  j["dropout_probability"] = options.view.dropout;
  j["frames_truth"] = ev.truth_frames;
  j["frames_in_result"] = ev.result_frames_matched;
  j["frames_lost"] = ev.truth_frames - ev.result_frames_matched;
  j["markers"] = ev.markers;
  j["markers_missing_from_result"] = ev.missing_names;
  j["samples_compared"] = ev.samples;
  j["rms_error_mm"] = ev.rms_mm;
  j["max_error_mm"] = ev.max_mm;
  j["ideal_dlt_rms_error_mm"] = ev.ideal_rms_mm;
  j["ideal_dlt_max_error_mm"] = ev.ideal_max_mm;
  // Noise-free the ideal is rounding error (1e-12 mm): no ratio.
  j["rms_over_ideal_ratio"] = ev.ideal_rms_mm > 1e-6 ? ev.rms_mm / ev.ideal_rms_mm : 0.0;
  j["observable_samples"] = ev.observable;
  j["markers_lost_samples"] = ev.lost;
  j["observable_apart_samples"] = ev.observable_apart;
  j["markers_lost_apart_samples"] = ev.lost_apart;
  j["markers_lost_apart_ambiguous_samples"] = ev.lost_apart_ambiguous;
  j["invented_samples"] = ev.invented;
  j["invented_overlapping_samples"] = ev.invented_overlapping;
  j["invented_coincident_samples"] = ev.invented_coincident;
  j["identity_swaps"] = ev.identity_swaps;
  j["mislabelled_samples"] = ev.mislabelled_samples;
  j["nearer_another_on_shared_blobs_samples"] = ev.nearer_another_on_shared_blobs;
  j["nearest_truth_swaps"] = ev.nearest_truth_swaps;
  j["latency_p50_ms"] = NumberOr(run.server_stats, "latency_p50_ms", -1);
  j["latency_p99_ms"] = NumberOr(run.server_stats, "latency_p99_ms", -1);
  j["wall_time_s"] = run.wall_time_s;
  // The synthetic studio's accuracy targets: noise-free, RMS <= 0.5 mm; with noise, RMS within
  // 20% of the ideal DLT of the same drawn centres. Always 0 swaps and no marker lost: the issue's
  // "every marker seen by >= 2 cameras", where seen means a blob of its own (lost_apart); the
  // stricter count of every marker drawn, even inside a neighbour's blob, is a target too.
  const bool noise_free = options.view.noise_px == 0;
  const double rms_bound = noise_free ? 0.5 : 1.2 * ev.ideal_rms_mm;
  const int frames_lost = ev.truth_frames - ev.result_frames_matched;
  const std::string rms_target =
      noise_free ? "RMS <= 0.5 mm" : "RMS <= 1.2 x ideal (" + Fixed(rms_bound, 2) + " mm)";
  nlohmann::json targets = nlohmann::json::array();
  targets.push_back({{"target", rms_target}, {"met", ev.samples > 0 && ev.rms_mm <= rms_bound}});
  targets.push_back({{"target", "0 identity swaps"}, {"met", ev.identity_swaps == 0}});
  targets.push_back(
      {{"target", "0 markers lost (seen apart by >= 2 cameras)"}, {"met", ev.lost_apart == 0}});
  targets.push_back(
      {{"target", "0 markers lost (drawn by >= 2 cameras, merged or not)"}, {"met", ev.lost == 0}});
  targets.push_back({{"target", "0 frames lost"}, {"met", frames_lost == 0}});
  targets.push_back({{"target", "0 invented samples (present where < 2 cameras drew it)"},
                     {"met", ev.invented == 0}});
  bool all_met = true;
  for (const auto& t : targets) all_met = all_met && t["met"].get<bool>();
  j["targets"] = targets;
  j["targets_met"] = all_met;
  nlohmann::json per_marker = nlohmann::json::array();
  for (const MarkerError& m : ev.per_marker)
    per_marker.push_back({{"name", m.name},
                          {"rms_error_mm", m.rms_mm},
                          {"samples", m.samples},
                          {"lost_samples", m.lost},
                          {"lost_apart_samples", m.lost_apart}});
  j["per_marker"] = per_marker;
  nlohmann::json invented = nlohmann::json::array();
  for (const InventedSample& s : ev.invented_samples)
    invented.push_back(
        {{"frame", s.frame},
         {"marker", s.marker < static_cast<int>(ev.per_marker.size()) ? ev.per_marker[s.marker].name
                                                                      : std::to_string(s.marker)},
         {"cameras_drawn", s.cameras_drawn},
         {"error_mm", s.error_mm},
         {"overlapping",
          s.overlapping >= 0 && s.overlapping < static_cast<int>(ev.per_marker.size())
              ? nlohmann::json(ev.per_marker[s.overlapping].name)
              : nlohmann::json(nullptr)},
         {"coincident", s.coincident}});
  j["invented"] = invented;
  if (!run.server_stats.is_null()) j["server"] = run.server_stats;
  return j;
}

std::string ReportTable(const nlohmann::json& r) {
  std::ostringstream out;
  out << "Synthetic studio: " << r["take"].get<std::string>() << ", " << r["cameras"].get<int>()
      << " cameras, " << Fixed(r["marker_diameter_mm"].get<double>(), 0) << " mm markers, noise "
      << Fixed(r["noise_px"].get<double>(), 2) << " px, dropout "
      << Fixed(r["dropout_probability"].get<double>(), 2) << "\n";
  out << Row("frames (result / truth)", std::to_string(r["frames_in_result"].get<int>()) + " / " +
                                            std::to_string(r["frames_truth"].get<int>()));
  out << Row("markers", std::to_string(r["markers"].get<int>()));
  out << Row("3D RMS error (mm)", Fixed(r["rms_error_mm"].get<double>(), 3));
  out << Row("3D max error (mm)", Fixed(r["max_error_mm"].get<double>(), 3));
  out << Row("ideal DLT RMS, same noise (mm)", Fixed(r["ideal_dlt_rms_error_mm"].get<double>(), 3));
  out << Row("markers lost (samples)", std::to_string(r["markers_lost_samples"].get<int>()) +
                                           " of " +
                                           std::to_string(r["observable_samples"].get<int>()));
  const int ambiguous = r.value("markers_lost_apart_ambiguous_samples", 0);
  out << Row("  of those seen apart by >= 2 cams",
             std::to_string(r.value("markers_lost_apart_samples", 0)) + " of " +
                 std::to_string(r.value("observable_apart_samples", 0)) +
                 (ambiguous > 0 ? " (" + std::to_string(ambiguous) +
                                      " where a hidden marker would be on the same blob)"
                                : ""));
  std::vector<std::string> not_counted;
  if (const int n = r.value("invented_overlapping_samples", 0); n > 0)
    not_counted.push_back(std::to_string(n) + " where the truth overlaps a marker drawn");
  if (const int n = r.value("invented_coincident_samples", 0); n > 0)
    not_counted.push_back(std::to_string(n) + " on another marker's blob at its place");
  std::string and_not_counted;
  for (const std::string& s : not_counted)
    and_not_counted += (and_not_counted.empty() ? " (and " : ", ") + s;
  if (!and_not_counted.empty()) and_not_counted += ")";
  out << Row("invented (drawn by < 2 cams)",
             std::to_string(r.value("invented_samples", 0)) + and_not_counted);
  const int shared = r.value("nearer_another_on_shared_blobs_samples", 0);
  out << Row("identity swaps (strict)",
             std::to_string(r["identity_swaps"].get<int>()) + " (" +
                 std::to_string(r.value("nearest_truth_swaps", 0)) + ")" +
                 (shared > 0 ? "; " + std::to_string(shared) +
                                   " samples nearer a neighbour on blobs shared in every camera"
                             : ""));
  out << Row("latency p50 / p99 (ms)", Fixed(r["latency_p50_ms"].get<double>(), 3) + " / " +
                                           Fixed(r["latency_p99_ms"].get<double>(), 3));
  out << Row("wall time (s)", Fixed(r["wall_time_s"].get<double>(), 1));
  std::string met, missed;
  for (const auto& t : r["targets"]) {
    std::string& list = t["met"].get<bool>() ? met : missed;
    list += (list.empty() ? "" : ", ") + t["target"].get<std::string>();
  }
  out << Row("targets met (issues 6, 7)", met.empty() ? "none" : met);
  out << Row("targets NOT met", missed.empty() ? "none" : missed);
  return out.str();
}

std::string LostSamplesCsv(const Evaluation& ev, const std::vector<std::string>& camera_names) {
  const auto names = [&](const std::vector<int>& cameras) {
    std::string out;
    for (const int c : cameras) {
      if (!out.empty()) out += ' ';
      out +=
          c >= 0 && c < static_cast<int>(camera_names.size()) ? camera_names[c] : std::to_string(c);
    }
    return out;
  };
  std::string csv = "frame,marker,cameras_drawn,cameras_apart,ambiguous\n";
  for (const LostSample& s : ev.lost_samples) {
    const std::string marker = s.marker < static_cast<int>(ev.per_marker.size())
                                   ? ev.per_marker[s.marker].name
                                   : std::to_string(s.marker);
    csv += std::to_string(s.frame) + ',' + marker + ',' + names(s.cameras_drawn) + ',' +
           names(s.cameras_apart) + ',' + (s.ambiguous ? '1' : '0') + '\n';
  }
  return csv;
}

}  // namespace mocap::studio
