#include "common/util/yaml_guard.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string_view>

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

std::string_view TrimRight(std::string_view line) {
  while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r')) {
    line.remove_suffix(1);
  }
  return line;
}

bool IsLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }

bool IsKeyChar(char c) { return IsLetter(c) || (c >= '0' && c <= '9') || c == '-'; }

// "key:" at the very start: a letter or '_' first, then letters, digits, '_' or '-', spaces.
bool StartsWithKey(std::string_view line) {
  if (line.empty() || !IsLetter(line[0])) return false;
  size_t i = 1;
  while (i < line.size() && IsKeyChar(line[i])) ++i;
  while (i < line.size() && line[i] == ' ') ++i;
  return i < line.size() && line[i] == ':';
}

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
  const size_t first_number = has_header ? 1 : 0;
  auto fail = [&](size_t number, const std::string& what) {
    return Error{source + ": line " + std::to_string(number) + ": " + what};
  };
  bool content_seen = false;
  size_t number = first_number;
  for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 1)) {
    ++number;
    const size_t end = std::min(text.find('\n', at + 1), text.size());
    const std::string_view line = TrimRight(std::string_view(text).substr(at + 1, end - at - 1));
    if (!line.empty() && line[0] == '%') return fail(number, "a '%' directive inside the document");
    if (line.rfind("---", 0) == 0 && line != "---") {
      return fail(number, "'---' must be alone on its line");
    }
    if (content_seen || line.empty() || line[0] == '#' || line == "---") continue;
    if (!StartsWithKey(line)) {
      return fail(number,
                  "expected a map of keys ('name: value' at the start of the line), found '" +
                      std::string(line.substr(0, 40)) + "'");
    }
    content_seen = true;
  }
  return text;
}

}  // namespace mocap
