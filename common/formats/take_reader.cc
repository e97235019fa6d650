#include "common/formats/take_reader.h"

#include <algorithm>
#include <cctype>

#include "common/formats/c3d_reader.h"
#include "common/formats/trc_reader.h"

namespace mocap {

StatusOr<MarkerTake> ReadTakeFile(const std::string& path) {
  const auto dot = path.rfind('.');
  std::string extension = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == "c3d") return ReadC3dFile(path);
  if (extension == "trc") return ReadTrcFile(path);
  return Error{path + ": unknown take format (expected a .c3d or .trc file)"};
}

}  // namespace mocap
