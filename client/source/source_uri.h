// Parsing of frame-source URIs: "scheme:target[?key=value&key=value]".
//
// Threading: pure functions; reentrant.
// Failure: an Error naming the URI and what is wrong (no scheme, empty target, a query item
// without '=', a duplicate key, a value that is not a number, an unknown key).
#pragma once

#include <map>
#include <set>
#include <string>

#include "common/util/status.h"

namespace mocap {

struct SourceUri {
  std::string text;    // the whole URI, for messages
  std::string scheme;  // "synth", "video", "images", "v4l2"
  std::string target;  // file, pattern or device path
  std::map<std::string, std::string> query;
};

// Splits at the first ':' and the last '?' (file names with '?' are not supported).
StatusOr<SourceUri> ParseSourceUri(const std::string& uri);

// Fails when the query holds a key not in `known` (a typo must not be silently ignored).
Status CheckQueryKeys(const SourceUri& uri, const std::set<std::string>& known);

// The query value of `key` as a number in [min, max], or `fallback` when the key is absent.
StatusOr<double> QueryNumber(const SourceUri& uri, const std::string& key, double fallback,
                             double min, double max);

}  // namespace mocap
