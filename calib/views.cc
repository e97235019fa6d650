#include "calib/views.h"

#include <glob.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

namespace mocap::calib {

StatusOr<std::vector<std::string>> ExpandImagePatterns(const std::vector<std::string>& patterns) {
  std::vector<std::string> files;
  for (const std::string& pattern : patterns) {
    if (pattern.find_first_of("*?[") == std::string::npos) {
      files.push_back(pattern);
      continue;
    }
    glob_t g{};
    const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
    if (rc != 0 || g.gl_pathc == 0) {
      globfree(&g);
      return Error{"'" + pattern + "': no file matches"};
    }
    std::vector<std::string> matched(g.gl_pathv, g.gl_pathv + g.gl_pathc);
    globfree(&g);
    std::sort(matched.begin(), matched.end());
    files.insert(files.end(), matched.begin(), matched.end());
  }
  if (files.empty()) return Error{"no image given"};
  return files;
}

StatusOr<DetectedViews> DetectBoardInFiles(const std::vector<std::string>& files,
                                           const BoardSpec& board,
                                           const DetectionOptions& options,
                                           std::ostream* progress) {
  DetectedViews out;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string& file = files[i];
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) return Error{file + ": no such file"};
    const cv::Mat image = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (image.empty()) return Error{file + ": cannot read as an image"};
    if (i == 0) out.image_size = image.size();
    if (image.size() != out.image_size) {
      return Error{file + ": image is " + std::to_string(image.cols) + "x" +
                   std::to_string(image.rows) + " but " + files[0] + " is " +
                   std::to_string(out.image_size.width) + "x" +
                   std::to_string(out.image_size.height)};
    }
    const std::string name = std::filesystem::path(file).filename().string();
    auto detection = DetectBoard(image, board, options);
    if (progress != nullptr) {
      *progress << "[" << i + 1 << "/" << files.size() << "] " << name << ": "
                << (detection ? std::to_string(detection->corners_px.size()) + " corners"
                              : std::string("board not found"))
                << std::endl;
    }
    out.found.push_back(detection.has_value());
    if (!detection) {
      out.skipped.push_back(file);
      continue;
    }
    out.views.push_back({file, std::move(detection->corners_px), detection->half_window_px});
  }
  return out;
}

}  // namespace mocap::calib
