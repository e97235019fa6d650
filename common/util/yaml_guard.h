// Checks on YAML text before OpenCV's parser (cv::FileStorage) sees it. OpenCV 4.6's YAML reader
// never returns on some inputs (scripts/fuzz: a '%' directive line after the first, a mangled
// header line, a NUL byte) and allocates what a corrupt file asks for, so every reader of a YAML
// file we did not write (camera, marker set, face markers, client init file) reads the file here,
// bounded, and parses its text with ParseYamlText (GuardYamlText first).
//
// Units: bytes. Pure functions of their input (ReadYamlFile reads one file); thread-safe.
// Failure: an Error naming the source (file name or label) and, for the text checks, the line.
#pragma once

#include <cstddef>
#include <exception>
#include <opencv2/core.hpp>
#include <string>
#include <utility>

#include "common/util/status.h"

namespace mocap {

constexpr size_t kMaxYamlBytes = 1 << 20;  // no YAML file of ours is near this

// The bytes of the regular file at `path`, at most kMaxYamlBytes. `what` names the kind of file
// in the errors ("a camera file").
StatusOr<std::string> ReadYamlFile(const std::string& path, const std::string& what);

// `yaml` ready for cv::FileStorage (MEMORY | FORMAT_YAML): "%YAML:1.0\n" is put in front when it
// does not start with "%YAML". Refused: more than kMaxYamlBytes, a NUL byte, a first line that is
// not exactly "%YAML:1.0", "%YAML 1.0", "%YAML:1.2" or "%YAML 1.2", a line after the first that
// starts with '%' (a directive inside the document), a line that starts with "---" and holds
// more, and a document that is not a map of keys: its first line that is not blank, a comment
// or "---" must start with "key:" (every file of ours is such a map). The last two: scripts/fuzz,
// "---[a]T" or an indented "[a]T" followed by a "-" line, OpenCV never returned.
StatusOr<std::string> GuardYamlText(const std::string& yaml, const std::string& source);

// `yaml` through GuardYamlText, then cv::FileStorage, then `parse(const cv::FileStorage&)`
// (which returns a StatusOr<T>). OpenCV's exceptions (cv::Exception, and std::length_error & co.
// from its parser) become an Error "SOURCE: malformed YAML (...)".
template <class Parse>
auto ParseYamlText(const std::string& yaml, const std::string& source, Parse parse)
    -> decltype(parse(std::declval<const cv::FileStorage&>())) {
  auto text = GuardYamlText(yaml, source);
  if (!text) return Error{text.error()};
  try {
    const cv::FileStorage fs(
        *text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return Error{source + ": cannot open as a YAML file"};
    return parse(fs);
  } catch (const cv::Exception& e) {
    return Error{source + ": malformed YAML (" + e.err + ")"};
  } catch (const std::exception& e) {
    return Error{source + ": malformed YAML (" + e.what() + ")"};
  }
}

}  // namespace mocap
