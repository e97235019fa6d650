#include "common/formats/bvh_reader.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>
#include <system_error>

namespace mocap {
namespace {

constexpr int kMaxChannelsPerJoint = 6;
constexpr const char* kChannelNames[] = {"Xposition", "Yposition", "Zposition",
                                         "Xrotation", "Yrotation", "Zrotation"};

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t at = 0;
  while (at < line.size()) {
    while (at < line.size() && IsBlank(line[at])) ++at;
    const size_t begin = at;
    while (at < line.size() && !IsBlank(line[at])) ++at;
    if (at > begin) tokens.push_back(line.substr(begin, at - begin));
  }
  return tokens;
}

std::optional<double> ParseFinite(std::string_view text) {
  if (text.size() > 1 && text[0] == '+' && text[1] != '-') text.remove_prefix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<long long> ParseInteger(std::string_view text) {
  long long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::string Quote(std::string_view text) {
  constexpr size_t kShown = 40;
  return "'" + std::string(text.substr(0, kShown)) + (text.size() > kShown ? "...'" : "'");
}

// Lines of at most kMaxBvhLineBytes, numbered from 1; a line is stored only up to the limit.
class LineReader {
 public:
  explicit LineReader(std::istream& in) : in_(in) {}

  // False at the end of the stream or on an error (then error() is set).
  bool Next(std::string* line) {
    line->clear();
    std::streambuf* buffer = in_.rdbuf();
    if (buffer == nullptr || at_end_) return false;
    bool any = false;
    for (auto c = buffer->sbumpc();; c = buffer->sbumpc()) {
      if (std::char_traits<char>::eq_int_type(c, std::char_traits<char>::eof())) {
        at_end_ = true;
        if (!any) return false;
        break;
      }
      any = true;
      if (c == '\n') break;
      if (line->size() == kMaxBvhLineBytes) {
        error_ = "line " + std::to_string(number_ + 1) + ": longer than " +
                 std::to_string(kMaxBvhLineBytes) + " bytes";
        return false;
      }
      line->push_back(std::char_traits<char>::to_char_type(c));
    }
    ++number_;
    return true;
  }
  // The next line that holds a token; false at the end or on an error.
  bool NextTokens(std::string* line, std::vector<std::string_view>* tokens) {
    while (Next(line)) {
      *tokens = Tokens(*line);
      if (!tokens->empty()) return true;
    }
    return false;
  }
  long long number() const { return number_; }
  const std::string& error() const { return error_; }

 private:
  std::istream& in_;
  bool at_end_ = false;
  long long number_ = 0;
  std::string error_;
};

class Parser {
 public:
  Parser(std::istream& in, const std::string& source) : lines_(in), source_(source) {}

  StatusOr<BvhMotion> Parse() {
    if (!Hierarchy() || !Motion()) return Error{error_};
    return std::move(bvh_);
  }

 private:
  struct Block {
    int joint = -1;  // the joint, or the owner of the End Site
    bool end_site = false;
    bool has_offset = false;
    bool has_channels = false;
    long long line = 0;
  };

  bool Fail(const std::string& what) {
    error_ = source_ + ": line " + std::to_string(lines_.number()) + ": " + what;
    return false;
  }
  bool FailAtEnd(const std::string& what) {
    error_ = source_ + ": " + (lines_.error().empty() ? what : lines_.error());
    return false;
  }
  std::string BlockName(const Block& b) const {
    return (b.end_site ? "the End Site of " : "") + Quote(bvh_.joints[b.joint].name);
  }

  bool Hierarchy() {
    std::string line;
    std::vector<std::string_view> t;
    if (!lines_.NextTokens(&line, &t)) return FailAtEnd("empty, expected HIERARCHY");
    if (t.size() != 1 || t[0] != "HIERARCHY")
      return Fail("expected HIERARCHY, found " + Quote(line));
    bool awaiting_brace = false;
    while (true) {
      if (!lines_.NextTokens(&line, &t)) {
        return FailAtEnd(bvh_.joints.empty() ? "ends before ROOT" : "ends inside the hierarchy");
      }
      if (awaiting_brace) {
        if (t.size() != 1 || t[0] != "{") return Fail("expected '{', found " + Quote(line));
        awaiting_brace = false;
        continue;
      }
      const std::string_view keyword = t[0];
      bool ok = true;
      if (keyword == "ROOT" || keyword == "JOINT") {
        ok = OpenJoint(keyword, line, t, &awaiting_brace);
      } else if (keyword == "End") {
        ok = OpenEndSite(t, &awaiting_brace);
      } else if (keyword == "OFFSET") {
        ok = Offset(t);
      } else if (keyword == "CHANNELS") {
        ok = Channels(t);
      } else if (keyword == "}" && t.size() == 1) {
        ok = Close();
        if (ok && open_.empty()) return true;
      } else {
        ok = Fail("unexpected " + Quote(keyword) + " in the hierarchy");
      }
      if (!ok) return false;
    }
  }

  bool OpenJoint(std::string_view keyword, const std::string& line,
                 const std::vector<std::string_view>& t, bool* awaiting_brace) {
    const bool root = keyword == "ROOT";
    if (root && !bvh_.joints.empty()) return Fail("a second ROOT (one skeleton per file)");
    if (!root && bvh_.joints.empty()) return Fail("JOINT before ROOT");
    if (!root && !ReadyForChildren()) return false;
    if (static_cast<int>(bvh_.joints.size()) >= kMaxBvhJoints) {
      return Fail("more than " + std::to_string(kMaxBvhJoints) + " joints");
    }
    // The name is the rest of the line (it may hold spaces); a trailing '{' opens the block.
    std::string_view rest = std::string_view(line).substr(t[0].data() + t[0].size() - line.data());
    const bool brace = t.size() >= 2 && t.back() == "{";
    if (brace) rest = rest.substr(0, t.back().data() - rest.data());
    while (!rest.empty() && IsBlank(rest.front())) rest.remove_prefix(1);
    while (!rest.empty() && IsBlank(rest.back())) rest.remove_suffix(1);
    if (rest.empty()) return Fail(std::string(keyword) + " without a name");
    BvhJoint joint;
    joint.name = std::string(rest);
    joint.parent = root ? -1 : open_.back().joint;
    joint.first_channel = bvh_.channel_count;
    const int index = static_cast<int>(bvh_.joints.size());
    if (joint.parent >= 0) bvh_.joints[joint.parent].children.push_back(index);
    bvh_.joints.push_back(std::move(joint));
    open_.push_back({index, false, false, false, lines_.number()});
    *awaiting_brace = !brace;
    return true;
  }

  bool OpenEndSite(const std::vector<std::string_view>& t, bool* awaiting_brace) {
    const bool brace = t.size() == 3 && t[2] == "{";
    if ((t.size() != 2 && !brace) || t[1] != "Site") return Fail("expected 'End Site'");
    if (open_.empty() || open_.back().end_site) return Fail("End Site outside a joint");
    if (!ReadyForChildren()) return false;
    BvhJoint& owner = bvh_.joints[open_.back().joint];
    if (owner.end_site) return Fail("a second End Site in " + Quote(owner.name));
    owner.end_site = Eigen::Vector3d::Zero();
    open_.push_back({open_.back().joint, true, false, false, lines_.number()});
    *awaiting_brace = !brace;
    return true;
  }

  // A JOINT or End Site may follow only a joint's OFFSET and CHANNELS.
  bool ReadyForChildren() {
    const Block& b = open_.back();
    if (b.end_site) return Fail("a JOINT inside " + BlockName(b));
    if (!b.has_offset || !b.has_channels) {
      return Fail(BlockName(b) + ": OFFSET and CHANNELS must come before its children");
    }
    return true;
  }

  bool Offset(const std::vector<std::string_view>& t) {
    if (open_.empty()) return Fail("OFFSET outside a joint");
    Block& b = open_.back();
    if (b.has_offset) return Fail(BlockName(b) + ": a second OFFSET");
    if (t.size() != 4) return Fail("OFFSET needs 3 numbers, found " + std::to_string(t.size() - 1));
    Eigen::Vector3d offset;
    for (int i = 0; i < 3; ++i) {
      const auto v = ParseFinite(t[i + 1]);
      if (!v) return Fail("OFFSET: " + Quote(t[i + 1]) + " is not a finite number");
      offset[i] = *v;
    }
    b.has_offset = true;
    BvhJoint& joint = bvh_.joints[b.joint];
    if (b.end_site) {
      joint.end_site = offset;
    } else {
      joint.offset = offset;
    }
    return true;
  }

  bool Channels(const std::vector<std::string_view>& t) {
    if (open_.empty() || open_.back().end_site) return Fail("CHANNELS outside a joint");
    Block& b = open_.back();
    if (!b.has_offset) return Fail(BlockName(b) + ": CHANNELS before OFFSET");
    if (b.has_channels) return Fail(BlockName(b) + ": a second CHANNELS");
    const auto n = t.size() >= 2 ? ParseInteger(t[1]) : std::nullopt;
    if (!n || *n < 0 || *n > kMaxChannelsPerJoint) {
      return Fail("CHANNELS: the count must be 0.." + std::to_string(kMaxChannelsPerJoint));
    }
    if (t.size() != static_cast<size_t>(*n) + 2) {
      return Fail("CHANNELS " + std::to_string(*n) + " names " + std::to_string(t.size() - 2));
    }
    BvhJoint& joint = bvh_.joints[b.joint];
    for (size_t i = 2; i < t.size(); ++i) {
      const auto channel = ParseBvhChannel(std::string(t[i]));
      if (!channel) return Fail("CHANNELS: unknown channel " + Quote(t[i]));
      for (BvhChannel c : joint.channels) {
        if (c == *channel) return Fail("CHANNELS: " + Quote(t[i]) + " twice");
      }
      joint.channels.push_back(*channel);
    }
    b.has_channels = true;
    bvh_.channel_count += static_cast<int>(*n);
    return true;
  }

  bool Close() {
    if (open_.empty()) return Fail("'}' without a block");
    const Block& b = open_.back();
    if (!b.has_offset)
      return Fail(BlockName(b) + " (line " + std::to_string(b.line) + ") has no OFFSET");
    if (!b.end_site && !b.has_channels) {
      return Fail(BlockName(b) + " (line " + std::to_string(b.line) + ") has no CHANNELS");
    }
    open_.pop_back();
    return true;
  }

  bool Motion() {
    std::string line;
    std::vector<std::string_view> t;
    if (!lines_.NextTokens(&line, &t)) return FailAtEnd("no MOTION after the hierarchy");
    if (t.size() != 1 || t[0] != "MOTION") return Fail("expected MOTION, found " + Quote(line));
    if (!lines_.NextTokens(&line, &t)) return FailAtEnd("ends before 'Frames:'");
    const auto frames = t.size() == 2 && t[0] == "Frames:" ? ParseInteger(t[1]) : std::nullopt;
    if (!frames) return Fail("expected 'Frames: N', found " + Quote(line));
    if (*frames < 0 || *frames > kMaxBvhFrames) {
      return Fail("Frames: " + std::to_string(*frames) + " is not 0.." +
                  std::to_string(kMaxBvhFrames));
    }
    const auto channels = static_cast<size_t>(bvh_.channel_count);
    if (static_cast<size_t>(*frames) * channels > kMaxBvhValues) {
      return Fail(std::to_string(*frames) + " frames x " + std::to_string(channels) +
                  " channels is more than " + std::to_string(kMaxBvhValues) + " numbers");
    }
    if (*frames > 0 && channels == 0) return Fail("frames, but the hierarchy has no channels");
    if (!lines_.NextTokens(&line, &t)) return FailAtEnd("ends before 'Frame Time:'");
    const auto time =
        t.size() == 3 && t[0] == "Frame" && t[1] == "Time:" ? ParseFinite(t[2]) : std::nullopt;
    if (!time || !(*time > 0))
      return Fail("expected 'Frame Time: SECONDS' (> 0), found " + Quote(line));
    bvh_.frame_time_s = *time;
    constexpr long long kReservedRows = 1 << 16;  // more only as rows arrive
    bvh_.frames.reserve(static_cast<size_t>(std::min(*frames, kReservedRows)));
    while (lines_.NextTokens(&line, &t)) {
      if (bvh_.frame_count() == *frames) {
        return Fail("a row after the " + std::to_string(*frames) + " frames of 'Frames:'");
      }
      if (t.size() != channels) {
        return Fail("frame " + std::to_string(bvh_.frame_count()) + ": " +
                    std::to_string(t.size()) + " numbers, the hierarchy has " +
                    std::to_string(channels) + " channels");
      }
      std::vector<double> row(channels);
      for (size_t i = 0; i < channels; ++i) {
        const auto v = ParseFinite(t[i]);
        if (!v) return Fail(Quote(t[i]) + " is not a finite number");
        row[i] = *v;
      }
      bvh_.frames.push_back(std::move(row));
    }
    if (!lines_.error().empty()) return FailAtEnd("");
    if (bvh_.frame_count() != *frames) {
      return FailAtEnd("'Frames: " + std::to_string(*frames) + "', but " +
                       std::to_string(bvh_.frame_count()) + " rows");
    }
    return true;
  }

  LineReader lines_;
  const std::string& source_;
  BvhMotion bvh_;
  std::vector<Block> open_;
  std::string error_;
};

}  // namespace

std::optional<BvhChannel> ParseBvhChannel(const std::string& name) {
  for (int i = 0; i < 6; ++i) {
    if (name == kChannelNames[i]) return static_cast<BvhChannel>(i);
  }
  return std::nullopt;
}

const char* BvhChannelName(BvhChannel channel) { return kChannelNames[static_cast<int>(channel)]; }

int BvhMotion::IndexOf(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

StatusOr<BvhMotion> ReadBvh(std::istream& in, const std::string& source_name) {
  return Parser(in, source_name).Parse();
}

StatusOr<BvhMotion> ReadBvhFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open"};
  return ReadBvh(in, path);
}

}  // namespace mocap
