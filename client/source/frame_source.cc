#include "client/source/frame_source.h"

#include "client/source/opencv_source.h"
#include "client/source/source_uri.h"
#include "client/source/synthetic_source.h"
#include "client/source/v4l2_source.h"

namespace mocap {

StatusOr<std::unique_ptr<FrameSource>> OpenFrameSource(const std::string& text,
                                                       const Camera& calibration) {
  auto uri = ParseSourceUri(text);
  if (!uri.ok()) return Error{uri.error()};
  if (uri->scheme == "synth") {
    auto source = SyntheticSource::Open(*uri, calibration);
    if (!source.ok()) return Error{source.error()};
    return std::unique_ptr<FrameSource>(std::move(source).value());
  }
  if (uri->scheme == "video" || uri->scheme == "images") return OpenOpenCvSource(*uri);
  if (uri->scheme == "v4l2") return OpenV4l2Source(*uri);
  return Error{"source '" + text + "': unknown scheme '" + uri->scheme +
               "' (expected synth:, video:, images: or v4l2:)"};
}

}  // namespace mocap
