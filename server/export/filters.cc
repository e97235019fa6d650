#include "server/export/filters.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

namespace mocap {
namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;
};

Biquad Design(double cutoff_hz, double rate_hz) {
  const double k = std::tan(M_PI * cutoff_hz / rate_hz);
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  const double b0 = k * k * norm;
  return {b0, 2 * b0, b0, 2 * (k * k - 1) * norm, (1 - std::sqrt(2.0) * k + k * k) * norm};
}

// One pass, starting in the steady state of x[0].
std::vector<double> Pass(const Biquad& f, const std::vector<double>& x) {
  std::vector<double> y(x.size());
  if (x.empty()) return y;
  double x1 = x[0], x2 = x[0], y1 = x[0], y2 = x[0];
  for (size_t i = 0; i < x.size(); ++i) {
    y[i] = f.b0 * x[i] + f.b1 * x1 + f.b2 * x2 - f.a1 * y1 - f.a2 * y2;
    x2 = x1, x1 = x[i], y2 = y1, y1 = y[i];
  }
  return y;
}

std::optional<double> ParseNumber(const std::string& text) {
  std::istringstream in(text);
  double value = 0;
  if (!(in >> value) || !in.eof() || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

}  // namespace

StatusOr<MarkerOneEuroOptions> ParseOneEuroParameters(const std::string& text) {
  const size_t comma = text.find(',');
  const std::string what = "One-Euro parameters '" + text + "'";
  if (comma == std::string::npos) return Error{what + ": expected MIN_CUTOFF,BETA (e.g. 2,200)"};
  const auto min_cutoff = ParseNumber(text.substr(0, comma));
  const auto beta = ParseNumber(text.substr(comma + 1));
  if (!min_cutoff || !(*min_cutoff > 0))
    return Error{what + ": MIN_CUTOFF must be a number > 0 (Hz)"};
  if (!beta || *beta < 0) return Error{what + ": BETA must be a number >= 0 (Hz per m/s)"};
  MarkerOneEuroOptions options;
  options.min_cutoff_hz = *min_cutoff;
  options.beta = *beta;
  return options;
}

StatusOr<std::optional<MarkerOneEuroOptions>> ParseLiveFilter(const std::string& spec) {
  if (spec == "none") return std::optional<MarkerOneEuroOptions>();
  if (spec == "one-euro") return std::optional<MarkerOneEuroOptions>(MarkerOneEuroOptions{});
  const std::string prefix = "one-euro:";
  if (spec.rfind(prefix, 0) == 0) {
    auto options = ParseOneEuroParameters(spec.substr(prefix.size()));
    if (!options.ok()) return Error{options.error()};
    return std::optional<MarkerOneEuroOptions>(*options);
  }
  return Error{"filter '" + spec + "': expected none, one-euro or one-euro:MIN_CUTOFF,BETA"};
}

std::string DescribeOneEuro(const MarkerOneEuroOptions& options) {
  return "One-Euro (min cut-off " + Number(options.min_cutoff_hz) + " Hz, beta " +
         Number(options.beta) + " Hz per m/s, velocity cut-off " + Number(options.d_cutoff_hz) +
         " Hz)";
}

void LiveMarkerFilter::Apply(Frame3D* frame, int64_t capture_t_ns) {
  if (filters_.size() < frame->markers.size())
    filters_.resize(frame->markers.size(), MarkerOneEuroFilter(options_));
  const double t_s = static_cast<double>(capture_t_ns) * 1e-9;
  for (size_t m = 0; m < frame->markers.size(); ++m) {
    auto& position = frame->markers[m].position_m;
    if (!position) {
      filters_[m].Reset();
      continue;
    }
    position = filters_[m].Filter(*position, t_s);
  }
}

Status OneEuroTake(MarkerTake* take, const MarkerOneEuroOptions& options) {
  if (!(take->frame_rate_hz > 0)) return Error{"--one-euro: the take has no frame rate"};
  const double metres = MetresPerUnit(take->units);
  for (int m = 0; m < take->marker_count(); ++m) {
    MarkerOneEuroFilter filter(options);
    for (int f = 0; f < take->frame_count(); ++f) {
      if (!take->IsVisible(f, m)) {
        filter.Reset();
        continue;
      }
      Eigen::Vector3d& p = take->positions[f][m];
      p = filter.Filter(p * metres, f / take->frame_rate_hz) / metres;
    }
  }
  return OkStatus();
}

std::vector<double> ButterworthFiltFilt(const std::vector<double>& x, double cutoff_hz,
                                        double rate_hz) {
  const Biquad f = Design(cutoff_hz, rate_hz);
  std::vector<double> forward = Pass(f, x);
  std::vector<double> reversed(forward.rbegin(), forward.rend());
  std::vector<double> back = Pass(f, reversed);
  return std::vector<double>(back.rbegin(), back.rend());
}

Status LowpassButterworth(MarkerTake* take, double cutoff_hz) {
  if (!(take->frame_rate_hz > 0) || !(cutoff_hz > 0) || cutoff_hz >= take->frame_rate_hz / 2) {
    return Error{"--lowpass " + std::to_string(cutoff_hz) + " Hz: must be above 0 and below " +
                 "half the frame rate (" + std::to_string(take->frame_rate_hz / 2) + " Hz)"};
  }
  const int frames = take->frame_count();
  for (int m = 0; m < take->marker_count(); ++m) {
    for (int start = 0; start < frames;) {
      if (!take->IsVisible(start, m)) {
        ++start;
        continue;
      }
      int end = start;
      while (end < frames && take->IsVisible(end, m)) ++end;
      for (int axis = 0; axis < 3; ++axis) {
        std::vector<double> x;
        for (int f = start; f < end; ++f) x.push_back(take->positions[f][m][axis]);
        const std::vector<double> y = ButterworthFiltFilt(x, cutoff_hz, take->frame_rate_hz);
        for (int f = start; f < end; ++f) take->positions[f][m][axis] = y[f - start];
      }
      start = end;
    }
  }
  return OkStatus();
}

std::vector<std::vector<bool>> FillGaps(MarkerTake* take, int max_gap) {
  const int frames = take->frame_count();
  std::vector<std::vector<bool>> filled(frames, std::vector<bool>(take->marker_count(), false));
  for (int m = 0; m < take->marker_count(); ++m) {
    auto& pos = take->positions;
    for (int f = 1; f < frames; ++f) {
      if (take->IsVisible(f, m) || !take->IsVisible(f - 1, m)) continue;
      const int a = f - 1;  // last seen before the gap
      int b = f;
      while (b < frames && !take->IsVisible(b, m)) ++b;
      if (b == frames || b - a - 1 > max_gap) {
        f = b;
        continue;
      }
      const double span = b - a;
      const Eigen::Vector3d pa = pos[a][m], pb = pos[b][m];
      // Tangents per frame from the neighbours, else the chord.
      const Eigen::Vector3d chord = (pb - pa) / span;
      const Eigen::Vector3d ta =
          a > 0 && take->IsVisible(a - 1, m) ? Eigen::Vector3d(pa - pos[a - 1][m]) : chord;
      const Eigen::Vector3d tb =
          b + 1 < frames && take->IsVisible(b + 1, m) ? Eigen::Vector3d(pos[b + 1][m] - pb) : chord;
      for (int g = a + 1; g < b; ++g) {
        const double s = (g - a) / span;
        const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
        const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
        pos[g][m] = h00 * pa + h10 * span * ta + h01 * pb + h11 * span * tb;
        filled[g][m] = true;
      }
      f = b;
    }
  }
  return filled;
}

}  // namespace mocap
