// The demo's report: the targets it says are met follow the evaluation's figures.
#include "studio/report.h"

#include <gtest/gtest.h>

namespace mocap::studio {
namespace {

Evaluation NoiseFree() {
  Evaluation ev;
  ev.truth_frames = ev.result_frames_matched = 10;
  ev.samples = ev.observable = ev.observable_apart = 20;
  ev.rms_mm = 0.4;
  ev.ideal_rms_mm = 1e-12;  // what the ideal DLT of exact centres gives: rounding error
  return ev;
}

bool Met(const nlohmann::json& report, const std::string& target) {
  for (const auto& t : report["targets"])
    if (t["target"] == target) return t["met"].get<bool>();
  ADD_FAILURE() << "no target '" << target << "'";
  return false;
}

TEST(ReportJson, NoiseFreeHasNoRatioToTheIdeal) {
  const nlohmann::json r = ReportJson(NoiseFree(), {}, {});
  EXPECT_EQ(r["rms_over_ideal_ratio"].get<double>(), 0.0);
  EXPECT_TRUE(r["targets_met"].get<bool>());
}

TEST(ReportJson, LostApartAndLostMergedAreSeparateTargets) {
  Evaluation ev = NoiseFree();
  ev.lost = 3;  // all three inside a neighbour's blob in all cameras but one
  nlohmann::json r = ReportJson(ev, {}, {});
  EXPECT_TRUE(Met(r, "0 markers lost (seen apart by >= 2 cameras)"));
  EXPECT_FALSE(Met(r, "0 markers lost (drawn by >= 2 cameras, merged or not)"));
  EXPECT_FALSE(r["targets_met"].get<bool>());
  ev.lost_apart = 1;
  r = ReportJson(ev, {}, {});
  EXPECT_FALSE(Met(r, "0 markers lost (seen apart by >= 2 cameras)"));
  EXPECT_EQ(r["markers_lost_apart_samples"].get<int>(), 1);
}

TEST(ReportJson, AnInventedSampleIsListedAndMissesItsTarget) {
  Evaluation ev = NoiseFree();
  ev.per_marker = {{"A"}, {"B"}};
  ev.invented = 1;
  ev.invented_samples = {{7, 1, {2}, 5.5}};
  const nlohmann::json r = ReportJson(ev, {}, {});
  EXPECT_FALSE(Met(r, "0 invented samples (present where < 2 cameras drew it)"));
  EXPECT_FALSE(r["targets_met"].get<bool>());
  ASSERT_EQ(r["invented"].size(), 1u);
  EXPECT_EQ(r["invented"][0]["frame"].get<int>(), 7);
  EXPECT_EQ(r["invented"][0]["marker"].get<std::string>(), "B");
  EXPECT_EQ(r["invented"][0]["cameras_drawn"], nlohmann::json::array({2}));
  EXPECT_EQ(r["invented"][0]["error_mm"].get<double>(), 5.5);
  EXPECT_TRUE(r["invented"][0]["overlapping"].is_null());
}

TEST(ReportJson, OneOnATruthOverlappingADrawnMarkerIsListedAndMeetsItAllTheSame) {
  Evaluation ev = NoiseFree();
  ev.per_marker = {{"A"}, {"B"}};
  ev.invented_overlapping = 1;
  ev.invented_samples = {{7, 1, {2}, 9.5, 0}};
  const nlohmann::json r = ReportJson(ev, {}, {});
  EXPECT_TRUE(Met(r, "0 invented samples (present where < 2 cameras drew it)"));
  EXPECT_EQ(r["invented_samples"].get<int>(), 0);
  EXPECT_EQ(r["invented_overlapping_samples"].get<int>(), 1);
  ASSERT_EQ(r["invented"].size(), 1u);
  EXPECT_EQ(r["invented"][0]["overlapping"].get<std::string>(), "A");
  EXPECT_NE(ReportTable(r).find("0 (and 1 where the truth overlaps a marker drawn)"),
            std::string::npos);
}

TEST(ReportJson, CoincidentAndAmbiguousSamplesAreListedApart) {
  Evaluation ev = NoiseFree();
  ev.per_marker = {{"A"}, {"B"}};
  ev.invented_overlapping = 1;
  ev.invented_coincident = 2;
  ev.invented_samples = {
      {7, 1, {2}, 9.5, 0}, {8, 1, {2}, 2.9, -1, true}, {9, 0, {1}, 3.1, -1, true}};
  ev.lost_apart = 3;
  ev.lost_apart_ambiguous = 1;
  ev.nearer_another_on_shared_blobs = 1;
  const nlohmann::json r = ReportJson(ev, {}, {});
  EXPECT_TRUE(Met(r, "0 invented samples (present where < 2 cameras drew it)"));
  EXPECT_FALSE(Met(r, "0 markers lost (seen apart by >= 2 cameras)"));  // ambiguous: lost too
  EXPECT_EQ(r["invented_coincident_samples"].get<int>(), 2);
  EXPECT_EQ(r["markers_lost_apart_ambiguous_samples"].get<int>(), 1);
  EXPECT_FALSE(r["invented"][0]["coincident"].get<bool>());
  EXPECT_TRUE(r["invented"][1]["coincident"].get<bool>());
  const std::string table = ReportTable(r);
  EXPECT_NE(table.find("0 (and 1 where the truth overlaps a marker drawn, 2 on another marker's "
                       "blob at its place)"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("(1 where a hidden marker would be on the same blob)"), std::string::npos)
      << table;
  EXPECT_EQ(r["nearer_another_on_shared_blobs_samples"].get<int>(), 1);
  EXPECT_NE(table.find("0 (0); 1 samples nearer a neighbour on blobs shared in every camera"),
            std::string::npos)
      << table;
}

// Every target is printed whole, each row on a line of its own, however long.
TEST(ReportTable, LongRowsArePrintedWhole) {
  Evaluation ev = NoiseFree();
  ev.lost = 1;
  const std::string table = ReportTable(ReportJson(ev, {}, {}));
  const size_t met = table.find("targets met");
  ASSERT_NE(met, std::string::npos);
  const std::string met_line = table.substr(met, table.find('\n', met) - met);
  EXPECT_NE(met_line.find("0 invented samples (present where < 2 cameras drew it)"),
            std::string::npos)
      << met_line;
  EXPECT_NE(table.find("\n  targets NOT met"), std::string::npos) << table;
}

TEST(ReportJson, NoisyRatioAndBound) {
  Evaluation ev = NoiseFree();
  ev.ideal_rms_mm = 3.0;
  ev.rms_mm = 3.5;
  EvaluationOptions options;
  options.view.noise_px = 0.2;
  const nlohmann::json r = ReportJson(ev, options, {});
  EXPECT_NEAR(r["rms_over_ideal_ratio"].get<double>(), 3.5 / 3.0, 1e-12);
  EXPECT_TRUE(Met(r, "RMS <= 1.2 x ideal (3.60 mm)"));
}

}  // namespace
}  // namespace mocap::studio
