// The take folder: everything about one take, under the server's --out folder.
//
//   OUT/20261213-093012_001/      date-time of the start (local time) _ take number (3 digits)
//     journal.mcj                 the journal (journal_format.h), appended while recording
//     take.json                   state ("recording", "finished", "recovered"), figures, what was
//                                 dropped on recovery; rewritten atomically
//     take.trc take.c3d take.bvh take.csv   the exports (when the take stopped, or on recovery)
//
// A folder is a take when it holds journal.mcj. A take is unfinished when take.json is missing or
// says "recording" (the server died): the next server start or `mocap-export --recover` reads
// its journal up to the last good record and exports it.
// Threading: plain functions on the file system; reentrant. Failure: an Error naming the folder.
#pragma once

#include <ctime>
#include <string>
#include <vector>

#include "common/util/status.h"

namespace mocap::take {

constexpr const char* kJournalFileName = "journal.mcj";
constexpr const char* kTakeStateFileName = "take.json";

// Creates OUT/<YYYYMMDD-HHMMSS>_<NNN> with NNN one more than the highest take number in OUT.
StatusOr<std::string> CreateTakeFolder(const std::string& out_dir, std::time_t start);
// OK when `dir` is a take folder; else an Error saying why ("DIR: not a take folder: no
// journal.mcj (is this the --out folder? its takes are ...)").
Status CheckTakeFolder(const std::string& dir);
std::string JournalPath(const std::string& dir);
// "recording", "finished", "recovered", or "" when take.json is missing or unreadable.
std::string ReadTakeState(const std::string& dir);
// Take folders in `out_dir` (sorted by name) whose state is "recording" or missing.
std::vector<std::string> FindUnfinishedTakes(const std::string& out_dir);
// Take folders in `out_dir`, sorted by name.
std::vector<std::string> ListTakes(const std::string& out_dir);

}  // namespace mocap::take
