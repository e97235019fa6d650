// One-Euro filter (Casiez, Roussel, Vogel, CHI 2012) on a value of N coordinates: a first-order
// low-pass whose cut-off rises with the speed, cutoff_hz = min_cutoff_hz + beta * |v|, with v
// the value's velocity (units per second, itself low-passed at d_cutoff_hz) and |v| its
// Euclidean norm: the N coordinates share one cut-off. A still value's jitter is smoothed and a
// fast one keeps little lag. The first sample (and the first after Reset) passes unchanged.
// Used by the server's marker filters (N = 3, server/export/filters.h) and the facial mode's
// per-coordinate smoothing (N = 1, client/face/one_euro.h).
// Units: values in any unit, times in seconds, beta in Hz per (unit / s).
// Threading: one instance per thread. Failure: none; a non-increasing time repeats the last output.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace mocap {

struct OneEuroParameters {
  double min_cutoff_hz;
  double beta;
  double d_cutoff_hz;
};

// The smoothing factor of a first-order low-pass at `cutoff_hz` over one step of `dt_s`.
inline double LowPassAlpha(double cutoff_hz, double dt_s) {
  const double tau_s = 1.0 / (2 * M_PI * cutoff_hz);
  return 1.0 / (1.0 + tau_s / dt_s);
}

template <int N>
class OneEuro {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  explicit OneEuro(OneEuroParameters parameters) : parameters_(parameters) {}

  Vector Filter(const Vector& value, double t_s) {
    if (!primed_) {
      primed_ = true;
      last_t_s_ = t_s;
      last_ = value;
      velocity_.setZero();
      return value;
    }
    const double dt_s = t_s - last_t_s_;
    if (!(dt_s > 0)) return last_;
    const Vector raw_velocity = (value - last_) / dt_s;
    velocity_ += LowPassAlpha(parameters_.d_cutoff_hz, dt_s) * (raw_velocity - velocity_);
    const double cutoff_hz = parameters_.min_cutoff_hz + parameters_.beta * velocity_.norm();
    last_ += LowPassAlpha(cutoff_hz, dt_s) * (value - last_);  // exact for a constant input
    last_t_s_ = t_s;
    return last_;
  }
  void Reset() { primed_ = false; }
  bool primed() const { return primed_; }

 private:
  OneEuroParameters parameters_;
  bool primed_ = false;
  double last_t_s_ = 0;
  Vector last_ = Vector::Zero();
  Vector velocity_ = Vector::Zero();
};

}  // namespace mocap
