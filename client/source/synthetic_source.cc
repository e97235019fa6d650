#include "client/source/synthetic_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "common/formats/take_reader.h"
#include "common/synth/disc_renderer.h"

namespace mocap {
namespace {

constexpr uint64_t kPixelNoiseStream = 101;
// The wrong-point draws, keyed by (seed, frame sequence, label): apart from the view's streams.
constexpr uint64_t kWrongPickStream = 201;
constexpr uint64_t kWrongAngleStream = 202;
constexpr uint64_t kWrongDistanceStream = 203;

int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

StatusOr<SyntheticSourceOptions> ParseOptions(const SourceUri& uri) {
  const Status keys = CheckQueryKeys(
      uri, {"marker_mm", "noise", "dropout", "seed", "blur", "pixel_noise", "frames", "wrong"});
  if (!keys.ok()) return Error{keys.error()};
  SyntheticSourceOptions options;
  const auto marker_mm = QueryNumber(uri, "marker_mm", 25, 0.1, 1000);
  const auto noise = QueryNumber(uri, "noise", 0, 0, 100);
  const auto dropout = QueryNumber(uri, "dropout", 0, 0, 1);
  const auto seed = QueryNumber(uri, "seed", 1, 0, 9.0e15);
  const auto blur = QueryNumber(uri, "blur", 0, 0, 50);
  const auto pixel_noise = QueryNumber(uri, "pixel_noise", 0, 0, 255);
  const auto frames = QueryNumber(uri, "frames", 0, 0, 1e9);
  const auto wrong = QueryNumber(uri, "wrong", 0, 0, 1);
  for (const auto* value :
       {&marker_mm, &noise, &dropout, &seed, &blur, &pixel_noise, &frames, &wrong}) {
    if (!value->ok()) return Error{value->error()};
  }
  options.view.marker_diameter_m = *marker_mm / 1000.0;
  options.view.noise_px = *noise;
  options.view.dropout = *dropout;
  options.view.seed = static_cast<uint64_t>(*seed);
  options.blur_sigma_px = *blur;
  options.pixel_noise = *pixel_noise;
  options.max_frames = static_cast<int>(*frames);
  options.wrong.probability = *wrong;
  options.wrong.seed = options.view.seed;
  return options;
}

// `p` + `offset`, or `p` - `offset` when the first leaves the image, clamped when both do.
Eigen::Vector2d MoveInsideImage(const Eigen::Vector2d& p, const Eigen::Vector2d& offset, int width,
                                int height) {
  const auto inside = [&](const Eigen::Vector2d& q) {
    return q.x() >= 0 && q.y() >= 0 && q.x() <= width - 1 && q.y() <= height - 1;
  };
  if (inside(p + offset)) return p + offset;
  if (inside(p - offset)) return p - offset;
  const Eigen::Vector2d q = p + offset;
  return {std::clamp(q.x(), 0.0, std::max(0, width - 1) * 1.0),
          std::clamp(q.y(), 0.0, std::max(0, height - 1) * 1.0)};
}

}  // namespace

int InjectWrongPoints(const WrongPointOptions& options, uint64_t sequence, int width, int height,
                      std::vector<protocol::Point2D>* points) {
  if (options.probability <= 0) return 0;
  int injected = 0;
  for (protocol::Point2D& point : *points) {
    if (point.marker_index < 0) continue;
    const auto label = static_cast<uint64_t>(point.marker_index);
    if (HashUniform(options.seed, sequence, label, kWrongPickStream) >= options.probability) {
      continue;
    }
    const double angle = 2 * M_PI * HashUniform(options.seed, sequence, label, kWrongAngleStream);
    const double distance_px =
        options.min_px + (options.max_px - options.min_px) *
                             HashUniform(options.seed, sequence, label, kWrongDistanceStream);
    const Eigen::Vector2d moved = MoveInsideImage(
        {point.x, point.y}, distance_px * Eigen::Vector2d(std::cos(angle), std::sin(angle)), width,
        height);
    point.x = moved.x();
    point.y = moved.y();
    ++injected;
  }
  return injected;
}

StatusOr<std::unique_ptr<SyntheticSource>> SyntheticSource::Open(const SourceUri& uri,
                                                                 const Camera& calibration) {
  if (calibration.image_width <= 0 || calibration.image_height <= 0) {
    return Error{"source '" + uri.text + "': the calibration has no image size"};
  }
  auto options = ParseOptions(uri);
  if (!options.ok()) return Error{options.error()};
  auto take = ReadTakeFile(uri.target);
  if (!take.ok()) return Error{"source '" + uri.text + "': " + take.error()};
  if (take->frame_count() == 0 || take->marker_count() == 0) {
    return Error{"source '" + uri.text + "': the take has no frames or no markers"};
  }
  return std::make_unique<SyntheticSource>(TakeToWorldMetres(*take), calibration, *options,
                                           uri.text);
}

SyntheticSource::SyntheticSource(MarkerTake take_in_world_m, const Camera& calibration,
                                 const SyntheticSourceOptions& options, std::string description)
    : take_(std::move(take_in_world_m)),
      camera_m_(calibration.InUnits(LengthUnit::kMetre)),
      options_(options),
      description_(std::move(description)) {
  if (options_.max_frames > 0 && options_.max_frames < take_.frame_count()) {
    take_.positions.resize(options_.max_frames);
  }
}

std::vector<SyntheticMarkerView> SyntheticSource::Truth(int frame) const {
  return ObserveSyntheticFrame(camera_m_, take_.positions.at(frame), static_cast<uint64_t>(frame),
                               options_.view);
}

cv::Mat SyntheticSource::Render(int frame) const { return RenderViews(Truth(frame), frame); }

cv::Mat SyntheticSource::RenderViews(const std::vector<SyntheticMarkerView>& views,
                                     int frame) const {
  cv::Mat image(camera_m_.image_height, camera_m_.image_width, CV_8UC1, cv::Scalar(0));
  for (const SyntheticMarkerView& view : views) {
    if (view.drawn) RenderDisc(&image, view.drawn_pixel, view.radius_px);
  }
  if (options_.blur_sigma_px > 0) {
    cv::GaussianBlur(image, image, cv::Size(0, 0), options_.blur_sigma_px);
  }
  if (options_.pixel_noise > 0) {
    // cv::RNG is deterministic for a given state: seed it from (seed, frame).
    const double u =
        HashUniform(options_.view.seed, static_cast<uint64_t>(frame), 0, kPixelNoiseStream);
    cv::RNG rng(static_cast<uint64_t>(u * 0x1.0p53) | 1);
    // Row by row, so the float noise stays in cache even for large frames.
    cv::Mat noise(1, image.cols, CV_32F);
    for (int row = 0; row < image.rows; ++row) {
      rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.pixel_noise);
      uchar* pixels = image.ptr<uchar>(row);
      const float* offsets = noise.ptr<float>(0);
      for (int col = 0; col < image.cols; ++col) {
        pixels[col] = cv::saturate_cast<uchar>(pixels[col] + offsets[col]);  // rounds, clips
      }
    }
  }
  return image;
}

ReadResult SyntheticSource::Read(Frame* frame, std::string* /*error*/) {
  if (next_frame_ >= take_.frame_count()) return ReadResult::kEnd;
  last_truth_ = Truth(next_frame_);
  frame->image = RenderViews(last_truth_, next_frame_);
  frame->sequence = static_cast<uint64_t>(next_frame_);
  frame->capture_t_ns = SteadyNowNs();
  ++next_frame_;
  return ReadResult::kFrame;
}

void SyntheticSource::InjectFaults(protocol::Frame2D* frame) {
  if (options_.wrong.probability <= 0) return;
  for (const protocol::Point2D& point : frame->points)
    labelled_points_seen_ += point.marker_index >= 0;
  wrong_points_injected_ +=
      InjectWrongPoints(options_.wrong, frame->sequence, width(), height(), &frame->points);
}

std::string SyntheticSource::FaultSummary() const {
  if (options_.wrong.probability <= 0) return "";
  char text[160];
  std::snprintf(text, sizeof(text),
                "wrong=%g: %llu of %llu labelled points replaced (%g-%g px off)",
                options_.wrong.probability, static_cast<unsigned long long>(wrong_points_injected_),
                static_cast<unsigned long long>(labelled_points_seen_), options_.wrong.min_px,
                options_.wrong.max_px);
  return text;
}

std::optional<std::vector<NamedPixel>> SyntheticSource::TrueInitialMarkers() const {
  std::vector<NamedPixel> markers;
  const std::vector<SyntheticMarkerView> views = Truth(0);
  for (std::size_t m = 0; m < views.size(); ++m) {
    if (views[m].radius_px > 0 && camera_m_.InImage(views[m].true_pixel)) {
      markers.push_back({take_.marker_names[m], views[m].true_pixel});
    }
  }
  return markers;
}

std::vector<std::optional<Eigen::Vector2d>> SyntheticSource::TruePixels() const {
  std::vector<std::optional<Eigen::Vector2d>> pixels(last_truth_.size());
  for (std::size_t m = 0; m < last_truth_.size(); ++m) {
    const SyntheticMarkerView& view = last_truth_[m];
    if (view.radius_px > 0 && camera_m_.InImage(view.true_pixel)) pixels[m] = view.true_pixel;
  }
  return pixels;
}

}  // namespace mocap
