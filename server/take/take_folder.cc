#include "server/take/take_folder.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace mocap::take {
namespace fs = std::filesystem;

namespace {
// The NNN of "YYYYMMDD-HHMMSS_NNN", or -1.
int TakeNumber(const std::string& name) {
  const size_t underscore = name.rfind('_');
  if (underscore == std::string::npos || underscore + 1 >= name.size()) return -1;
  const std::string digits = name.substr(underscore + 1);
  if (digits.size() > 6 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return -1;
  return std::stoi(digits);
}
}  // namespace

std::string JournalPath(const std::string& dir) { return (fs::path(dir) / kJournalFileName).string(); }

std::vector<std::string> ListTakes(const std::string& out_dir) {
  std::vector<std::string> takes;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out_dir, ec)) {
    if (entry.is_directory(ec) && fs::exists(entry.path() / kJournalFileName, ec)) {
      takes.push_back(entry.path().string());
    }
  }
  std::sort(takes.begin(), takes.end());
  return takes;
}

StatusOr<std::string> CreateTakeFolder(const std::string& out_dir, std::time_t start) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return Error{out_dir + ": cannot create the --out folder: " + ec.message()};
  int number = 0;
  for (const auto& entry : fs::directory_iterator(out_dir, ec)) {
    number = std::max(number, TakeNumber(entry.path().filename().string()));
  }
  std::tm local{};
  localtime_r(&start, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    char name[64];
    std::snprintf(name, sizeof name, "%s_%03d", stamp, number + 1 + attempt);
    const fs::path dir = fs::path(out_dir) / name;
    if (fs::create_directory(dir, ec)) return dir.string();
    if (ec) return Error{dir.string() + ": cannot create the take folder: " + ec.message()};
  }
  return Error{out_dir + ": cannot find a free take folder name"};
}

Status CheckTakeFolder(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Error{dir + ": not a take folder: no such folder"};
  if (fs::exists(fs::path(dir) / kJournalFileName, ec)) return OkStatus();
  std::string hint;
  const std::vector<std::string> takes = ListTakes(dir);
  if (!takes.empty()) {
    hint = " (it holds " + std::to_string(takes.size()) + " takes, e.g. " +
           fs::path(takes.back()).filename().string() + ")";
  }
  return Error{dir + ": not a take folder: no " + kJournalFileName + hint};
}

std::string ReadTakeState(const std::string& dir) {
  std::ifstream in(fs::path(dir) / kTakeStateFileName);
  if (!in) return "";
  const nlohmann::json json = nlohmann::json::parse(in, nullptr, false);
  if (json.is_discarded() || !json.is_object() || !json.contains("state") ||
      !json["state"].is_string()) {
    return "";
  }
  return json["state"].get<std::string>();
}

std::vector<std::string> FindUnfinishedTakes(const std::string& out_dir) {
  std::vector<std::string> unfinished;
  for (const std::string& dir : ListTakes(out_dir)) {
    const std::string state = ReadTakeState(dir);
    if (state.empty() || state == "recording") unfinished.push_back(dir);
  }
  return unfinished;
}

}  // namespace mocap::take
