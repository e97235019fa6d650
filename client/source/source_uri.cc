#include "client/source/source_uri.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace mocap {

StatusOr<SourceUri> ParseSourceUri(const std::string& text) {
  SourceUri uri;
  uri.text = text;
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0) {
    return Error{"source '" + text + "': expected SCHEME:TARGET (synth:, video:, images:, v4l2:)"};
  }
  uri.scheme = text.substr(0, colon);
  std::string rest = text.substr(colon + 1);
  const auto question = rest.rfind('?');
  if (question != std::string::npos) {
    std::istringstream items(rest.substr(question + 1));
    rest.resize(question);
    std::string item;
    while (std::getline(items, item, '&')) {
      if (item.empty()) continue;
      const auto equals = item.find('=');
      if (equals == std::string::npos || equals == 0) {
        return Error{"source '" + text + "': query item '" + item + "' is not key=value"};
      }
      const std::string key = item.substr(0, equals);
      if (!uri.query.emplace(key, item.substr(equals + 1)).second) {
        return Error{"source '" + text + "': '" + key + "' given twice"};
      }
    }
  }
  uri.target = rest;
  if (uri.target.empty())
    return Error{"source '" + text + "': nothing after '" + uri.scheme + ":'"};
  return uri;
}

Status CheckQueryKeys(const SourceUri& uri, const std::set<std::string>& known) {
  for (const auto& [key, value] : uri.query) {
    if (known.count(key) == 0) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      return Error{"source '" + uri.text + "': unknown option '" + key + "' (known: " + list + ")"};
    }
  }
  return OkStatus();
}

StatusOr<double> QueryNumber(const SourceUri& uri, const std::string& key, double fallback,
                             double min, double max) {
  const auto it = uri.query.find(key);
  if (it == uri.query.end()) return fallback;
  const std::string& text = it->second;
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(value) || value < min || value > max) {
    std::ostringstream range;
    range << "a number in [" << min << ", " << max << "]";
    return Error{"source '" + uri.text + "': " + key + "='" + text + "' is not " + range.str()};
  }
  return value;
}

}  // namespace mocap
