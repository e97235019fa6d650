#include "studio/evaluation.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "common/geometry/triangulation.h"
#include "common/synth/disc_renderer.h"

namespace mocap::studio {
namespace {

struct RunningError {
  double sum_sq = 0;
  double max = 0;
  int count = 0;
  void Add(double e) {
    sum_sq += e * e;
    max = std::max(max, e);
    ++count;
  }
  double Rms() const { return count > 0 ? std::sqrt(sum_sq / count) : 0.0; }
};

struct DrawnMarker {
  std::vector<Observation> observations;  // the cameras' drawn centres
  std::vector<int> cameras_drawn;         // rig index of each observation
  std::vector<int> cameras_apart;         // cameras where its disc is a blob of its own
  // Of cameras_apart, those where a marker hidden by dropout projects within coincident_px of
  // its drawn centre.
  int apart_ambiguous = 0;
  // Cameras that did not draw it (dropout) but drew another marker within coincident_px of
  // its projection.
  int coincident = 0;
};

// Whether any marker other than m that `is_other(n)` accepts is within `within_px` of `at` in
// the camera's views, by `pixel_of(n)`.
template <typename Accept, typename PixelOf>
bool AnotherWithin(const std::vector<SyntheticMarkerView>& views, size_t m,
                   const Eigen::Vector2d& at, double within_px, Accept is_other, PixelOf pixel_of) {
  for (size_t n = 0; n < views.size(); ++n)
    if (n != m && is_other(views[n]) && (pixel_of(views[n]) - at).norm() <= within_px) return true;
  return false;
}

// For each marker of `views`: drawn, and its disc a connected foreground blob (8-connected,
// grey > foreground_level) that holds no other marker's centre. Renders the discs as the
// synthetic camera does into `image` (reused between calls).
std::vector<bool> DrawnApart(const std::vector<SyntheticMarkerView>& views, const Camera& camera,
                             int foreground_level, cv::Mat* image) {
  image->create(camera.image_height, camera.image_width, CV_8UC1);
  image->setTo(0);
  for (const SyntheticMarkerView& view : views)
    if (view.drawn) RenderDisc(image, view.drawn_pixel, view.radius_px);
  cv::Mat foreground = *image > foreground_level, blob_of_pixel;
  const int blobs = cv::connectedComponents(foreground, blob_of_pixel, 8, CV_32S);
  std::vector<int> blob(views.size(), 0), centres_in_blob(blobs, 0);
  for (size_t m = 0; m < views.size(); ++m) {
    if (!views[m].drawn) continue;
    const int col = static_cast<int>(std::lround(views[m].drawn_pixel.x()));
    const int row = static_cast<int>(std::lround(views[m].drawn_pixel.y()));
    if (col < 0 || row < 0 || col >= blob_of_pixel.cols || row >= blob_of_pixel.rows) continue;
    blob[m] = blob_of_pixel.at<int>(row, col);
    if (blob[m] > 0) ++centres_in_blob[blob[m]];
  }
  std::vector<bool> apart(views.size(), false);
  for (size_t m = 0; m < views.size(); ++m) apart[m] = blob[m] > 0 && centres_in_blob[blob[m]] == 1;
  return apart;
}

// Per truth frame and marker: what the cameras drew.
std::vector<DrawnMarker> DrawnObservations(const std::vector<Camera>& cameras,
                                           const std::vector<Eigen::Vector3d>& frame,
                                           uint64_t frame_index, const EvaluationOptions& options,
                                           cv::Mat* image) {
  std::vector<DrawnMarker> drawn(frame.size());
  for (size_t c = 0; c < cameras.size(); ++c) {
    SyntheticViewOptions view = options.view;
    view.seed = options.seed_base + c;
    const auto views = ObserveSyntheticFrame(cameras[c], frame, frame_index, view);
    const auto apart = DrawnApart(views, cameras[c], options.foreground_level, image);
    const auto hidden = [](const SyntheticMarkerView& v) { return v.dropped; };
    const auto shown = [](const SyntheticMarkerView& v) { return v.drawn; };
    const auto true_pixel = [](const SyntheticMarkerView& v) { return v.true_pixel; };
    const auto drawn_pixel = [](const SyntheticMarkerView& v) { return v.drawn_pixel; };
    for (size_t m = 0; m < views.size(); ++m) {
      if (views[m].dropped) {
        drawn[m].coincident +=
            AnotherWithin(views, m, views[m].true_pixel, options.coincident_px, shown, drawn_pixel);
      }
      if (!views[m].drawn) continue;
      drawn[m].observations.push_back({&cameras[c], views[m].drawn_pixel});
      drawn[m].cameras_drawn.push_back(static_cast<int>(c));
      if (!apart[m]) continue;
      drawn[m].cameras_apart.push_back(static_cast<int>(c));
      drawn[m].apart_ambiguous +=
          AnotherWithin(views, m, views[m].drawn_pixel, options.coincident_px, hidden, true_pixel);
    }
  }
  return drawn;
}

// Index of the truth marker nearest to `p` in frame `f`.
int NearestTruthMarker(const MarkerTake& truth, int f, const Eigen::Vector3d& p) {
  int best = -1;
  double best_d = INFINITY;
  for (int m = 0; m < truth.marker_count(); ++m) {
    if (!truth.IsVisible(f, m)) continue;
    const double d = (truth.positions[f][m] - p).norm();
    if (d < best_d) best_d = d, best = m;
  }
  return best;
}

// A marker other than m that >= 2 cameras drew in frame f, within `within_m` of m's truth
// (the nearest), or -1; -1 too when the truth does not have m there.
int OverlappingDrawnMarker(const MarkerTake& truth, int f, int m,
                           const std::vector<DrawnMarker>& drawn, double within_m) {
  if (!truth.IsVisible(f, m)) return -1;
  int best = -1;
  double best_d = within_m;
  for (int n = 0; n < truth.marker_count(); ++n) {
    if (n == m || !truth.IsVisible(f, n) || drawn[n].observations.size() < 2) continue;
    const double d = (truth.positions[f][n] - truth.positions[f][m]).norm();
    if (d < best_d) best_d = d, best = n;
  }
  return best;
}

}  // namespace

Evaluation EvaluateTake(const MarkerTake& truth_in, const MarkerTake& result_in,
                        const std::vector<NamedCamera>& rig, const EvaluationOptions& options) {
  const MarkerTake truth = TakeToWorldMetres(truth_in);
  const MarkerTake result = TakeToWorldMetres(result_in);
  std::vector<Camera> cameras;
  for (const NamedCamera& nc : rig) cameras.push_back(nc.camera.InUnits(LengthUnit::kMetre));

  Evaluation ev;
  ev.truth_frames = truth.frame_count();
  std::vector<int> result_index(truth.marker_count(), -1);
  for (int m = 0; m < truth.marker_count(); ++m) {
    for (int r = 0; r < result.marker_count(); ++r)
      if (result.marker_names[r] == truth.marker_names[m]) result_index[m] = r;
    if (result_index[m] < 0)
      ev.missing_names.push_back(truth.marker_names[m]);
    else
      ++ev.markers;
  }

  RunningError ours, ideal;
  std::vector<RunningError> per_marker(truth.marker_count());
  std::vector<int> lost_per_marker(truth.marker_count(), 0);
  std::vector<int> lost_apart_per_marker(truth.marker_count(), 0);
  cv::Mat image;
  std::vector<bool> was_mislabelled(truth.marker_count(), false);
  std::vector<bool> was_nearer_another(truth.marker_count(), false);
  const double marker_radius_m = options.view.marker_diameter_m / 2;
  for (int f = 0; f < truth.frame_count(); ++f) {
    const int row = f + 1 - result.first_frame;  // the result numbers take frame index i as i + 1
    const bool has_row = row >= 0 && row < result.frame_count();
    ev.result_frames_matched += has_row;
    const auto drawn = DrawnObservations(cameras, truth.positions[f], f, options, &image);
    for (int m = 0; m < truth.marker_count(); ++m) {
      const bool observable = drawn[m].observations.size() >= 2;
      const bool observable_apart = drawn[m].cameras_apart.size() >= 2;
      ev.observable_apart += observable_apart;
      if (observable) {
        ++ev.observable;
        const auto p = TriangulateDlt(drawn[m].observations);
        if (p) ideal.Add((p->point_in_world - truth.positions[f][m]).norm());
      }
      const int r = result_index[m];
      const bool present = has_row && r >= 0 && result.IsVisible(row, r);
      if (!present) {
        if (observable) ++ev.lost, ++lost_per_marker[m];
        const bool ambiguous =
            observable_apart &&
            static_cast<int>(drawn[m].cameras_apart.size()) - drawn[m].apart_ambiguous < 2;
        if (observable_apart) ++ev.lost_apart, ++lost_apart_per_marker[m];
        ev.lost_apart_ambiguous += ambiguous;
        if (observable) {
          ev.lost_samples.push_back(
              {f, m, drawn[m].cameras_drawn, drawn[m].cameras_apart, ambiguous});
        }
        continue;
      }
      const Eigen::Vector3d& p = result.positions[row][r];
      const double e = (p - truth.positions[f][m]).norm();
      if (!observable) {
        const int overlapping = OverlappingDrawnMarker(truth, f, m, drawn, 2 * marker_radius_m);
        const bool coincident =
            overlapping < 0 && drawn[m].observations.size() + drawn[m].coincident >= 2;
        if (overlapping >= 0) {
          ++ev.invented_overlapping;
        } else if (coincident) {
          ++ev.invented_coincident;
        } else {
          ++ev.invented;
        }
        ev.invented_samples.push_back({f, m, drawn[m].cameras_drawn,
                                       truth.IsVisible(f, m) ? 1000 * e : -1.0, overlapping,
                                       coincident});
      }
      if (!truth.IsVisible(f, m)) continue;
      ours.Add(e);
      per_marker[m].Add(e);
      const int nearest = NearestTruthMarker(truth, f, p);
      const bool nearer_another = nearest != m;
      if (nearer_another && !was_nearer_another[m]) ++ev.nearest_truth_swaps;
      was_nearer_another[m] = nearer_another;
      // Two solid markers cannot be closer than a diameter: there the recorded truth itself is
      // wrong and the two are one blob in every camera, so which is which cannot be judged.
      const bool indistinct =
          nearer_another &&
          (truth.positions[f][nearest] - truth.positions[f][m]).norm() < 2 * marker_radius_m;
      // Within a diameter of its own truth, of a marker no 2 cameras drew apart: a biased
      // measurement on blobs it shares with its neighbours, not another marker's blobs.
      const bool on_shared_blobs = drawn[m].cameras_apart.size() < 2 && e <= 2 * marker_radius_m;
      const bool wrong_side = nearer_another && e > marker_radius_m && !indistinct;
      const bool mislabelled = wrong_side && !on_shared_blobs;
      ev.mislabelled_samples += mislabelled;
      ev.nearer_another_on_shared_blobs += wrong_side && on_shared_blobs;
      if (mislabelled && !was_mislabelled[m]) ++ev.identity_swaps;
      was_mislabelled[m] = mislabelled;
    }
  }
  ev.samples = ours.count;
  ev.rms_mm = 1000 * ours.Rms();
  ev.max_mm = 1000 * ours.max;
  ev.ideal_rms_mm = 1000 * ideal.Rms();
  ev.ideal_max_mm = 1000 * ideal.max;
  for (int m = 0; m < truth.marker_count(); ++m)
    ev.per_marker.push_back({truth.marker_names[m], 1000 * per_marker[m].Rms(), per_marker[m].count,
                             lost_per_marker[m], lost_apart_per_marker[m]});
  return ev;
}

}  // namespace mocap::studio
