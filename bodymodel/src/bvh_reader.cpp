// BVH reader: parseBvh() and readBvh(), strict and safe on hostile input (the hierarchy is
// parsed iteratively with an explicit stack, nesting and the motion data's size are bounded
// before anything is allocated), plus BvhMotion's queries and the channel-name helpers.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "humanfit/bodymodel/bvh.h"
#include "humanfit/core/error.h"

namespace humanfit {

const char* bvhChannelName(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::Xposition:
      return "Xposition";
    case BvhChannel::Yposition:
      return "Yposition";
    case BvhChannel::Zposition:
      return "Zposition";
    case BvhChannel::Xrotation:
      return "Xrotation";
    case BvhChannel::Yrotation:
      return "Yrotation";
    case BvhChannel::Zrotation:
      return "Zrotation";
  }
  return "?";
}

bool isBvhPositionChannel(BvhChannel channel) {
  return channel == BvhChannel::Xposition || channel == BvhChannel::Yposition || channel == BvhChannel::Zposition;
}

int bvhChannelAxis(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::Xposition:
    case BvhChannel::Xrotation:
      return 0;
    case BvhChannel::Yposition:
    case BvhChannel::Yrotation:
      return 1;
    case BvhChannel::Zposition:
    case BvhChannel::Zrotation:
      return 2;
  }
  return 0;
}

int BvhMotion::numFrames() const { return static_cast<int>(frames.rows()); }

int BvhMotion::numJoints() const { return static_cast<int>(joints.size()); }

int BvhMotion::numChannels() const {
  int count = 0;
  for (const BvhJoint& joint : joints) count += static_cast<int>(joint.channels.size());
  return count;
}

int BvhMotion::jointIndex(const std::string& name) const {
  for (std::size_t joint = 0; joint < joints.size(); ++joint) {
    if (joints[joint].name == name) return static_cast<int>(joint);
  }
  constexpr std::size_t kShown = 8;
  std::string known;
  for (std::size_t joint = 0; joint < joints.size() && joint < kShown; ++joint) {
    known += (joint == 0 ? "" : ", ") + joints[joint].name;
  }
  if (joints.size() > kShown) known += ", ...";
  throw Error("no joint named '" + name + "' in the BVH motion; its " + std::to_string(joints.size()) + " joints are " +
              (joints.empty() ? std::string("none") : known));
}

namespace {

bool isSpace(char character) {
  return character == ' ' || character == '\t' || character == '\r' || character == '\v' || character == '\f' ||
         character == '\n';
}

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && isSpace(text.front())) text.remove_prefix(1);
  while (!text.empty() && isSpace(text.back())) text.remove_suffix(1);
  return text;
}

void splitWords(std::string_view line, std::vector<std::string_view>& words) {
  words.clear();
  std::size_t index = 0;
  while (index < line.size()) {
    while (index < line.size() && isSpace(line[index])) ++index;
    const std::size_t begin = index;
    while (index < line.size() && !isSpace(line[index])) ++index;
    if (index > begin) words.push_back(line.substr(begin, index - begin));
  }
}

// "'text'", cut to 40 characters, with bytes that are not printable ASCII shown as '?'.
std::string inQuotes(std::string_view text) {
  constexpr std::size_t kLimit = 40;
  std::string result = "'";
  for (std::size_t index = 0; index < text.size() && index < kLimit; ++index) {
    const unsigned char character = static_cast<unsigned char>(text[index]);
    result += (character >= 32 && character < 127) ? static_cast<char>(character) : '?';
  }
  if (text.size() > kLimit) result += "...";
  return result + "'";
}

bool parseDouble(std::string_view word, double& value) {
  if (word.size() > 1 && word.front() == '+' && word[1] != '-' && word[1] != '+') word.remove_prefix(1);
  if (word.empty()) return false;
  const char* end = word.data() + word.size();
  const auto result = std::from_chars(word.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

bool parseInteger(std::string_view word, long long& value) {
  if (word.size() > 1 && word.front() == '+' && word[1] != '-' && word[1] != '+') word.remove_prefix(1);
  if (word.empty()) return false;
  const char* end = word.data() + word.size();
  const auto result = std::from_chars(word.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

// The text as lines (without '\n' and a trailing '\r'), counting from 1.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {
    // A UTF-8 byte order mark before HIERARCHY is not part of the content.
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") position_ = 3;
  }

  bool next(std::string_view& line) {
    if (position_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', position_);
    if (end == std::string_view::npos) end = text_.size();
    line = text_.substr(position_, end - position_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    position_ = end < text_.size() ? end + 1 : end;
    ++line_number_;
    return true;
  }

  // The next line that is not blank, split into `words`; false at the end of the text.
  bool nextContent(std::string_view& line, std::vector<std::string_view>& words) {
    while (next(line)) {
      splitWords(line, words);
      if (!words.empty()) {
        last_content_line_ = line_number_;
        return true;
      }
    }
    return false;
  }

  int lineNumber() const { return line_number_; }
  // The last line that was not blank (1 for a blank file), where a truncated file ended.
  int lastContentLine() const { return last_content_line_; }
  // The offset of the first byte not yet returned.
  std::size_t position() const { return position_; }

 private:
  std::string_view text_;
  std::size_t position_ = 0;
  int line_number_ = 0;
  int last_content_line_ = 1;
};

// A '{' not yet closed: of a joint's block or of its End Site.
struct OpenBlock {
  int joint = 0;
  bool end_site = false;
  int line = 0;
};

enum class Expect { OpenBrace, Offset, Channels, Body, EndSiteOffset, EndSiteClose };

class BvhParser {
 public:
  BvhParser(const std::string& text, const std::string& source) : text_(text), source_(source), cursor_(text) {}

  BvhMotion parse() {
    parseHierarchy();
    parseMotion();
    return std::move(motion_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw Error(source_ + ": line " + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void failHere(const std::string& what) const { fail(cursor_.lineNumber(), what); }

  std::string jointLabel(int joint) const { return "joint '" + motion_.joints[joint].name + "'"; }

  // What the current line holds, for "found ..." in messages.
  std::string found() const { return inQuotes(trimmed(line_)); }

  bool nextContent() { return cursor_.nextContent(line_, words_); }

  void parseHierarchy() {
    if (!nextContent()) fail(1, "the file is empty (expected 'HIERARCHY')");
    if (words_.size() != 1 || words_[0] != "HIERARCHY") {
      failHere("expected 'HIERARCHY' as the first line of a BVH file, found " + found());
    }
    if (!nextContent()) fail(cursor_.lastContentLine(), "the file ended after HIERARCHY (expected 'ROOT <name>')");
    if (words_[0] != "ROOT") failHere("expected 'ROOT <name>' after HIERARCHY, found " + found());
    addJoint(-1);
    Expect expect = Expect::OpenBrace;
    bool pending_end_site = false;
    int pending_line = cursor_.lineNumber();
    while (true) {
      if (!nextContent()) failAtEndOfHierarchy(expect, pending_end_site, pending_line);
      switch (expect) {
        case Expect::OpenBrace: {
          const int joint = pending_end_site ? stack_.back().joint : motion_.numJoints() - 1;
          if (words_.size() != 1 || words_[0] != "{") {
            failHere("expected '{' after " + std::string(pending_end_site ? "the End Site of " : "") +
                     jointLabel(joint) + " on line " + std::to_string(pending_line) + ", found " + found());
          }
          if (static_cast<int>(stack_.size()) >= kBvhMaxNesting) {
            failHere("the hierarchy nests more than " + std::to_string(kBvhMaxNesting) +
                     " blocks deep (a broken or hostile file?)");
          }
          stack_.push_back({joint, pending_end_site, cursor_.lineNumber()});
          expect = pending_end_site ? Expect::EndSiteOffset : Expect::Offset;
          break;
        }
        case Expect::Offset:
          if (words_[0] != "OFFSET") {
            failHere("expected 'OFFSET x y z' first in " + jointLabel(stack_.back().joint) + ", found " + found());
          }
          motion_.joints[stack_.back().joint].offset = parseOffset("OFFSET of " + jointLabel(stack_.back().joint));
          expect = Expect::Channels;
          break;
        case Expect::Channels:
          if (words_[0] != "CHANNELS") {
            failHere("expected 'CHANNELS <n> <names>' after the OFFSET of " + jointLabel(stack_.back().joint) +
                     ", found " + found());
          }
          parseChannels(stack_.back().joint);
          expect = Expect::Body;
          break;
        case Expect::Body:
          expect = parseBodyLine(pending_end_site, pending_line);
          if (stack_.empty()) return;
          break;
        case Expect::EndSiteOffset: {
          const int joint = stack_.back().joint;
          if (words_[0] != "OFFSET") {
            failHere("an End Site holds only an OFFSET: expected 'OFFSET x y z' in the End Site of " +
                     jointLabel(joint) + ", found " + found());
          }
          motion_.joints[joint].end_site = parseOffset("End Site OFFSET of " + jointLabel(joint));
          motion_.joints[joint].has_end_site = true;
          expect = Expect::EndSiteClose;
          break;
        }
        case Expect::EndSiteClose:
          if (words_.size() != 1 || words_[0] != "}") {
            failHere("an End Site holds only an OFFSET: expected '}' to close the End Site of " +
                     jointLabel(stack_.back().joint) + " (opened on line " + std::to_string(stack_.back().line) +
                     "), found " + found());
          }
          stack_.pop_back();
          expect = Expect::Body;
          break;
      }
    }
  }

  // A line inside a joint's block after its CHANNELS: JOINT, End Site or '}'.
  Expect parseBodyLine(bool& pending_end_site, int& pending_line) {
    const OpenBlock& block = stack_.back();
    const std::string_view keyword = words_[0];
    if (keyword == "JOINT") {
      addJoint(block.joint);
      pending_end_site = false;
      pending_line = cursor_.lineNumber();
      return Expect::OpenBrace;
    }
    if (keyword == "End" && words_.size() == 2 && words_[1] == "Site") {
      if (motion_.joints[block.joint].has_end_site) failHere(jointLabel(block.joint) + " has a second End Site");
      pending_end_site = true;
      pending_line = cursor_.lineNumber();
      return Expect::OpenBrace;
    }
    if (keyword == "}" && words_.size() == 1) {
      stack_.pop_back();
      root_closed_line_ = cursor_.lineNumber();
      return Expect::Body;
    }
    const std::string where = " in " + jointLabel(block.joint) + " (opened on line " + std::to_string(block.line) + ")";
    if (keyword == "MOTION") {
      failHere("MOTION before the hierarchy is closed: expected '}'" + where +
               (stack_.size() > 1 ? " and " + std::to_string(stack_.size() - 1) + " more" : std::string()));
    }
    if (keyword == "ROOT") failHere("a second ROOT" + where + ": a BVH file has exactly one ROOT");
    if (keyword == "OFFSET" || keyword == "CHANNELS") {
      failHere("a second " + std::string(keyword) + where + " (expected JOINT, End Site or '}')");
    }
    if (keyword == "{") failHere("a '{' without a JOINT or End Site before it" + where);
    failHere("unknown keyword " + inQuotes(keyword) + where + " (expected JOINT, End Site or '}')");
  }

  [[noreturn]] void failAtEndOfHierarchy(Expect expect, bool pending_end_site, int pending_line) const {
    const int line = cursor_.lastContentLine();
    if (expect == Expect::OpenBrace) {
      fail(line, "the file ended after the " + std::string(pending_end_site ? "End Site" : "joint") + " on line " +
                     std::to_string(pending_line) + " (expected '{')");
    }
    const OpenBlock& block = stack_.back();
    fail(line, "the file ended inside the hierarchy: " + std::string(block.end_site ? "the End Site of " : "") +
                   jointLabel(block.joint) + " opened on line " + std::to_string(block.line) + " is not closed (" +
                   std::to_string(stack_.size()) + " '{' without '}')");
  }

  // A ROOT or JOINT line: its name is the rest of the line, trimmed.
  void addJoint(int parent) {
    const std::string_view keyword = words_[0];
    const std::size_t name_begin = static_cast<std::size_t>(keyword.data() - line_.data()) + keyword.size();
    const std::string name(trimmed(line_.substr(name_begin)));
    if (name.empty()) failHere(std::string(keyword) + " without a name");
    const auto [existing, inserted] = name_lines_.emplace(name, cursor_.lineNumber());
    if (!inserted) {
      failHere("the joint name " + inQuotes(name) + " is used twice (first on line " +
               std::to_string(existing->second) + "); names must be unique");
    }
    BvhJoint joint;
    joint.name = name;
    joint.parent = parent;
    motion_.joints.push_back(std::move(joint));
  }

  double parseFinite(std::string_view word, const std::string& what) const {
    double value = 0;
    if (!parseDouble(word, value)) failHere(what + ": cannot parse " + inQuotes(word) + " as a number");
    if (!std::isfinite(value)) failHere(what + ": " + inQuotes(word) + " is not a finite number");
    return value;
  }

  Eigen::Vector3d parseOffset(const std::string& what) const {
    if (words_.size() != 4) {
      failHere(what + " needs exactly 3 numbers, found " + std::to_string(words_.size() - 1) + " in " + found());
    }
    return Eigen::Vector3d(parseFinite(words_[1], what), parseFinite(words_[2], what), parseFinite(words_[3], what));
  }

  void parseChannels(int joint_index) {
    BvhJoint& joint = motion_.joints[joint_index];
    const std::string what = "CHANNELS of " + jointLabel(joint_index);
    long long count = 0;
    if (words_.size() < 2 || !parseInteger(words_[1], count)) {
      failHere(what + ": expected 'CHANNELS <n> <names>' with n an integer, found " + found());
    }
    if (count < 0 || count > 6) {
      failHere(what + ": " + inQuotes(words_[1]) + " channels, but a joint has 0 to 6 channels");
    }
    const std::size_t names = words_.size() - 2;
    if (names != static_cast<std::size_t>(count)) {
      failHere(what + ": CHANNELS " + std::to_string(count) + " declares " + std::to_string(count) + " channels but " +
               std::to_string(names) + " names follow");
    }
    static const BvhChannel kAll[] = {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition,
                                      BvhChannel::Xrotation, BvhChannel::Yrotation, BvhChannel::Zrotation};
    for (std::size_t index = 2; index < words_.size(); ++index) {
      const BvhChannel* channel = nullptr;
      for (const BvhChannel& candidate : kAll) {
        if (words_[index] == bvhChannelName(candidate)) channel = &candidate;
      }
      if (channel == nullptr) {
        failHere(what + ": unknown channel name " + inQuotes(words_[index]) +
                 " (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)");
      }
      for (BvhChannel previous : joint.channels) {
        if (previous == *channel) failHere(what + ": the channel " + inQuotes(words_[index]) + " appears twice");
      }
      joint.channels.push_back(*channel);
    }
    if (channel_count_ > std::numeric_limits<int>::max() - 6) failHere("more channels than humanfit supports");
    joint.first_channel = channel_count_;
    channel_count_ += static_cast<int>(count);
  }

  void parseMotion() {
    if (!nextContent()) fail(cursor_.lastContentLine(), "the file ended after the hierarchy (expected MOTION)");
    if (words_[0] == "}" && words_.size() == 1) {
      failHere("an extra '}': the ROOT's block was already closed on line " + std::to_string(root_closed_line_));
    }
    if (words_[0] == "ROOT") {
      failHere("a second ROOT: a BVH file has exactly one ROOT (the first, " + inQuotes(motion_.joints[0].name) +
               ", ended on line " + std::to_string(root_closed_line_) + ")");
    }
    if (words_.size() != 1 || words_[0] != "MOTION") failHere("expected MOTION after the hierarchy, found " + found());

    if (!nextContent()) fail(cursor_.lastContentLine(), "the file ended after MOTION (expected 'Frames: <count>')");
    long long frame_count = 0;
    if (words_[0] != "Frames:") failHere("expected 'Frames: <count>' after MOTION, found " + found());
    if (words_.size() != 2 || !parseInteger(words_[1], frame_count)) {
      failHere("expected 'Frames: <count>' with the count a non-negative integer, found " + found());
    }
    if (frame_count < 0) failHere("the frame count " + std::to_string(frame_count) + " is negative");
    const int frames_line = cursor_.lineNumber();

    if (!nextContent())
      fail(cursor_.lastContentLine(), "the file ended after 'Frames:' (expected 'Frame Time: <seconds>')");
    if (words_.size() < 2 || words_[0] != "Frame" || words_[1] != "Time:") {
      failHere("expected 'Frame Time: <seconds>' after 'Frames:', found " + found());
    }
    double frame_time = 0;
    if (words_.size() != 3 || !parseDouble(words_[2], frame_time)) {
      failHere("expected 'Frame Time: <seconds>' with one number, found " + found());
    }
    if (!std::isfinite(frame_time) || frame_time <= 0) {
      failHere("the frame time " + inQuotes(words_[2]) + " must be a finite number of seconds greater than 0");
    }
    motion_.frame_time = frame_time;

    // Bound the frames by what the rest of the file can hold before allocating them: each
    // value takes at least 2 bytes ("0 "), the last one 1. When they cannot fit, the values
    // are only counted, to say where they end.
    const std::uint64_t channels = static_cast<std::uint64_t>(channel_count_);
    const std::uint64_t remaining = text_.size() - cursor_.position();
    const std::uint64_t frames = static_cast<std::uint64_t>(frame_count);
    const bool fits = channels == 0 || frames <= ((remaining + 1) / 2) / channels;
    if (fits && frame_count > std::numeric_limits<int>::max()) {
      fail(frames_line, "the frame count " + std::to_string(frame_count) + " is larger than humanfit supports");
    }
    readFrames(frame_count, fits, frames_line);
  }

  // The values after 'Frame Time', as one white-space separated stream, stored in
  // `motion_.frames` when `store` (else only counted: they cannot all be there).
  void readFrames(long long frame_count, bool store, int frames_line) {
    const long long channels = channel_count_;
    const long long expected = channels == 0 ? 0
                               : frame_count > std::numeric_limits<long long>::max() / channels
                                   ? std::numeric_limits<long long>::max()
                                   : frame_count * channels;
    if (store) motion_.frames.resize(static_cast<Eigen::Index>(frame_count), static_cast<Eigen::Index>(channels));
    std::vector<int> column_joint(static_cast<std::size_t>(channels));
    for (int joint = 0; joint < motion_.numJoints(); ++joint) {
      for (std::size_t k = 0; k < motion_.joints[joint].channels.size(); ++k) {
        column_joint[static_cast<std::size_t>(motion_.joints[joint].first_channel) + k] = joint;
      }
    }
    const auto describe = [&](long long value_index) {
      const long long column = value_index % channels;
      const BvhJoint& joint = motion_.joints[column_joint[static_cast<std::size_t>(column)]];
      return "frame " + std::to_string(value_index / channels + 1) + " of " + std::to_string(frame_count) + ", value " +
             std::to_string(column + 1) + " of " + std::to_string(channels) + " (" +
             bvhChannelName(joint.channels[static_cast<std::size_t>(column - joint.first_channel)]) + " of joint " +
             inQuotes(joint.name) + ")";
    };

    const std::string_view text(text_);
    std::size_t index = cursor_.position();
    int line = cursor_.lineNumber() + 1;
    int last_value_line = cursor_.lineNumber();
    long long count = 0;
    while (index < text.size()) {
      const char character = text[index];
      if (character == '\n') {
        ++line;
        ++index;
        continue;
      }
      if (isSpace(character)) {
        ++index;
        continue;
      }
      const std::size_t begin = index;
      while (index < text.size() && !isSpace(text[index])) ++index;
      const std::string_view word = text.substr(begin, index - begin);
      if (count == expected) {
        fail(line, "text after the motion data: 'Frames: " + std::to_string(frame_count) + "' with " +
                       std::to_string(channels) + " channels makes " + std::to_string(expected) + " values, then " +
                       inQuotes(word) + " follows");
      }
      double value = 0;
      if (!parseDouble(word, value)) fail(line, describe(count) + ": cannot parse " + inQuotes(word) + " as a number");
      if (!std::isfinite(value)) fail(line, describe(count) + ": " + inQuotes(word) + " is not a finite number");
      if (store) {
        motion_.frames(static_cast<Eigen::Index>(count / channels), static_cast<Eigen::Index>(count % channels)) =
            value;
      }
      ++count;
      last_value_line = line;
    }
    if (count < expected) {
      fail(last_value_line, "the motion data ends in frame " + std::to_string(count / channels + 1) + " of " +
                                std::to_string(frame_count) + ", after " + std::to_string(count % channels) +
                                " of its " + std::to_string(channels) + " values (is the file truncated, or " +
                                "'Frames: " + std::to_string(frame_count) + "' on line " + std::to_string(frames_line) +
                                " wrong?)");
    }
  }

  const std::string& text_;
  const std::string& source_;
  LineCursor cursor_;
  std::string_view line_;
  std::vector<std::string_view> words_;
  std::vector<OpenBlock> stack_;
  std::unordered_map<std::string, int> name_lines_;
  int channel_count_ = 0;
  int root_closed_line_ = 0;
  BvhMotion motion_;
};

}  // namespace

BvhMotion parseBvh(const std::string& text, const std::string& source) { return BvhParser(text, source).parse(); }

BvhMotion readBvh(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw Error(path + ": is a folder, not a BVH file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw Error(path + ": cannot open the BVH file (does it exist, and is it readable?)");
  std::string text((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  if (stream.bad()) throw Error(path + ": reading the BVH file failed");
  return parseBvh(text, path);
}

}  // namespace humanfit
