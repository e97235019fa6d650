#include "client/face/face_take.h"

#include <cstdio>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "common/formats/bvh_writer.h"
#include "common/util/atomic_file.h"

namespace mocap {
namespace {

constexpr int kMaxTakes = 999;

std::string Number(double value, const char* format) {
  char text[48];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

std::vector<std::optional<cv::Point2f>> RelativeToNose(
    const std::vector<std::optional<cv::Point2f>>& image_px, double scale) {
  std::vector<std::optional<cv::Point2f>> out(image_px.size());
  if (image_px.empty() || !image_px[0]) return out;
  const cv::Point2f nose = *image_px[0];
  for (size_t m = 0; m < image_px.size(); ++m) {
    if (!image_px[m]) continue;
    out[m] = cv::Point2f(static_cast<float>((image_px[m]->x - nose.x) * scale),
                         static_cast<float>((nose.y - image_px[m]->y) * scale));
  }
  return out;
}

double MeanFramePeriod(const std::vector<double>& time_s) {
  if (time_s.size() < 2) return 0;
  return (time_s.back() - time_s.front()) / static_cast<double>(time_s.size() - 1);
}

void WriteFaceCsv(std::ostream& out, const FaceTake& take) {
  out << "frame,time_s";
  for (const std::string& name : take.marker_names) out << "," << name << "_x," << name << "_y";
  out << "\n";
  for (int f = 0; f < take.frame_count(); ++f) {
    out << f << "," << Number(take.time_s[f], "%.6f");
    for (const auto& p : take.positions[f]) {
      if (p) {
        out << "," << Number(p->x, "%.4f") << "," << Number(p->y, "%.4f");
      } else {
        out << ",,";
      }
    }
    out << "\n";
  }
}

MarkerTake ToBvhTake(const FaceTake& take) {
  MarkerTake bvh;
  bvh.marker_names = take.marker_names;
  const double period = MeanFramePeriod(take.time_s);
  bvh.frame_rate_hz = period > 0 ? 1.0 / period : 30.0;
  bvh.up_axis = UpAxis::kY;
  std::vector<Eigen::Vector3d> last(take.marker_names.size(), Eigen::Vector3d::Zero());
  // Before a marker is first seen it sits where it is first seen.
  for (size_t m = 0; m < last.size(); ++m) {
    for (int f = 0; f < take.frame_count(); ++f) {
      if (const auto& p = take.positions[f][m]) {
        last[m] = {p->x, p->y, 0};
        break;
      }
    }
  }
  for (int f = 0; f < take.frame_count(); ++f) {
    for (size_t m = 0; m < last.size(); ++m) {
      if (const auto& p = take.positions[f][m]) last[m] = {p->x, p->y, 0};
    }
    last[0] = Eigen::Vector3d::Zero();  // the nose is the origin
    bvh.positions.push_back(last);
  }
  return bvh;
}

FaceTake SmoothFaceTake(const FaceTake& take, const OneEuroOptions& options) {
  FaceTake out = take;
  for (size_t m = 1; m < take.marker_names.size(); ++m) {
    std::vector<std::optional<cv::Point2f>> track;
    for (const auto& frame : take.positions) track.push_back(frame[m]);
    const auto smoothed = SmoothTrack(track, take.time_s, options);
    for (size_t f = 0; f < smoothed.size(); ++f) out.positions[f][m] = smoothed[f];
  }
  return out;
}

StatusOr<std::string> NextTakeStem(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(dir, error)) return Error{dir + ": output folder does not exist"};
  for (int n = 1; n <= kMaxTakes; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "take_%03d", n);
    const std::string stem = (fs::path(dir) / name).string();
    if (!fs::exists(stem + ".bvh", error) && !fs::exists(stem + ".csv", error)) return stem;
  }
  return Error{dir + ": take_001 to take_999 all exist"};
}

StatusOr<std::string> SaveFaceTake(const std::string& dir, const FaceTake& take,
                                   const FaceTake* smoothed) {
  if (take.frame_count() == 0) return Error{dir + ": the take has no frame, nothing written"};
  StatusOr<std::string> stem = NextTakeStem(dir);
  if (!stem.ok()) return stem;
  auto write_csv = [](const std::string& path, const FaceTake& t) {
    std::ostringstream csv;
    WriteFaceCsv(csv, t);
    return WriteFileAtomically(path, csv.str());
  };
  if (Status s = write_csv(stem.value() + ".csv", take); !s.ok()) return Error{s.error()};
  if (smoothed) {
    if (Status s = write_csv(stem.value() + ".smooth.csv", *smoothed); !s.ok()) {
      return Error{s.error()};
    }
  }
  BvhOptions options;
  options.reference_marker = 0;
  const FaceTake& animated = smoothed ? *smoothed : take;
  if (Status s = WriteBvhFile(stem.value() + ".bvh", ToBvhTake(animated), options); !s.ok()) {
    return Error{s.error()};
  }
  return stem;
}

}  // namespace mocap
