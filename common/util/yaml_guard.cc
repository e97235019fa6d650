#include "common/util/yaml_guard.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace mocap {

StatusOr<std::string> ReadYamlFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return Error{path + ": no such file"};
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return Error{path + ": cannot read (" + ec.message() + ")"};
  if (size > kMaxYamlBytes)
    return Error{path + ": " + std::to_string(size) + " bytes is too big for " + what + " (limit " +
                 std::to_string(kMaxYamlBytes) + ")"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open " + what};
  std::string text;
  text.reserve(static_cast<size_t>(size));
  // Bounded again while reading: the file may grow between the size check and the read.
  std::istreambuf_iterator<char> it(in), end;
  for (; it != end && text.size() <= kMaxYamlBytes; ++it) text.push_back(*it);
  if (in.bad()) return Error{path + ": cannot read"};
  if (text.size() > kMaxYamlBytes) return Error{path + ": grew over the limit while read"};
  return text;
}

namespace {

bool IsYamlHeader(const std::string& line) {
  return line == "%YAML:1.0" || line == "%YAML 1.0" || line == "%YAML:1.2" || line == "%YAML 1.2";
}

}  // namespace

StatusOr<std::string> GuardYamlText(const std::string& yaml, const std::string& source) {
  if (yaml.size() > kMaxYamlBytes)
    return Error{source + ": " + std::to_string(yaml.size()) +
                 " bytes of YAML, over the limit of " + std::to_string(kMaxYamlBytes)};
  const size_t nul = yaml.find('\0');
  if (nul != std::string::npos) {
    const size_t line = 1 + std::count(yaml.begin(), yaml.begin() + nul, '\n');
    return Error{source + ": line " + std::to_string(line) + ": NUL byte in YAML text"};
  }
  const bool has_header = yaml.rfind("%YAML", 0) == 0;
  std::string text = has_header ? yaml : "%YAML:1.0\n" + yaml;
  const std::string first_line = text.substr(0, text.find_first_of("\r\n"));
  if (!IsYamlHeader(first_line))
    return Error{source + ": line 1: '" + first_line.substr(0, 40) +
                 "' is not a YAML header (%YAML:1.0)"};
  // Lines are numbered as in `yaml` (the header we add is not one of them).
  const size_t added_lines = has_header ? 0 : 1;
  for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 1)) {
    if (at + 1 < text.size() && text[at + 1] == '%') {
      const size_t line = 1 + std::count(text.begin(), text.begin() + at + 1, '\n') - added_lines;
      return Error{source + ": line " + std::to_string(line) +
                   ": a '%' directive inside the document"};
    }
  }
  return text;
}

}  // namespace mocap
