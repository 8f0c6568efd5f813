// BVH writer: writeBvh(), tab-indented, one frame per line, numbers in the shortest form
// that reads back exactly (std::to_chars), written atomically. The motion is checked first
// so that what is written reads back as the same motion.

#include <charconv>
#include <cmath>
#include <ostream>
#include <string>
#include <unordered_set>
#include <vector>

#include "humanfit/bodymodel/bvh.h"
#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"

namespace humanfit {
namespace {

void appendNumber(std::string& text, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  text.append(buffer, result.ptr);
}

void appendVector(std::string& text, const Eigen::Vector3d& vector) {
  for (int axis = 0; axis < 3; ++axis) {
    text += ' ';
    appendNumber(text, vector[axis]);
  }
}

bool isSpaceOrControl(char character) { return static_cast<unsigned char>(character) <= ' ' || character == '\x7f'; }

// Throws humanfit::Error "<path>: cannot write: <problem>" for a motion that would not read
// back as itself.
void checkWritable(const BvhMotion& motion, const std::string& path) {
  const auto fail = [&](const std::string& problem) {
    throw Error(path + ": cannot write the BVH motion: " + problem);
  };
  if (motion.joints.empty()) fail("it has no joints (a BVH file needs a ROOT)");
  if (!std::isfinite(motion.frame_time) || motion.frame_time <= 0) {
    fail("the frame time must be a finite number of seconds greater than 0");
  }
  std::unordered_set<std::string> names;
  std::vector<int> chain;  // the open ancestors of the next joint, root first
  int channels = 0;
  for (int index = 0; index < motion.numJoints(); ++index) {
    const BvhJoint& joint = motion.joints[index];
    const std::string label = "joint " + std::to_string(index) + " ('" + joint.name + "')";
    if (joint.name.empty()) fail("joint " + std::to_string(index) + " has no name");
    if (isSpaceOrControl(joint.name.front()) || isSpaceOrControl(joint.name.back())) {
      fail(label + ": a name cannot start or end with white space");
    }
    for (char character : joint.name) {
      if (character == '\n' || character == '\r') fail(label + ": a name cannot hold a line break");
    }
    if (!names.insert(joint.name).second) fail(label + ": the name is used by an earlier joint too");
    if (index == 0 && joint.parent != -1) fail("joint 0 must be the root (parent -1)");
    if (index > 0) {
      if (joint.parent < 0 || joint.parent >= index) fail(label + ": its parent must be an earlier joint");
      while (!chain.empty() && chain.back() != joint.parent) chain.pop_back();
      if (chain.empty()) {
        fail(label +
             ": the joints are not in depth-first order (its parent's block was already closed by a "
             "joint of another branch)");
      }
    }
    chain.push_back(index);
    if (static_cast<int>(chain.size()) + (joint.has_end_site ? 1 : 0) > kBvhMaxNesting) {
      fail(label + ": the hierarchy would nest more than " + std::to_string(kBvhMaxNesting) + " blocks deep");
    }
    if (!joint.offset.allFinite() || !joint.end_site.allFinite()) fail(label + ": its OFFSET is not finite");
    if (joint.channels.size() > 6) fail(label + ": more than 6 channels");
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      const int kind = static_cast<int>(joint.channels[k]);
      if (kind < 0 || kind > 5) fail(label + ": an invalid channel");
      for (std::size_t previous = 0; previous < k; ++previous) {
        if (joint.channels[previous] == joint.channels[k]) fail(label + ": a repeated channel");
      }
    }
    if (joint.first_channel != channels) {
      fail(label + ": first_channel is " + std::to_string(joint.first_channel) + " but the joints before it have " +
           std::to_string(channels) + " channels");
    }
    channels += static_cast<int>(joint.channels.size());
  }
  if (motion.frames.cols() != channels) {
    fail("frames has " + std::to_string(motion.frames.cols()) + " columns but the joints have " +
         std::to_string(channels) + " channels");
  }
  if (!motion.frames.allFinite()) {
    for (Eigen::Index row = 0; row < motion.frames.rows(); ++row) {
      for (Eigen::Index column = 0; column < motion.frames.cols(); ++column) {
        if (!std::isfinite(motion.frames(row, column))) {
          fail("frame " + std::to_string(row) + ", column " + std::to_string(column) + " is not a finite number");
        }
      }
    }
  }
}

// Writes `buffer` to `stream` and clears it once it holds more than 1 MiB, or when `always`.
void flush(std::ostream& stream, std::string& buffer, bool always) {
  if (always || buffer.size() > (1u << 20)) {
    stream.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    buffer.clear();
  }
}

void writeContent(const BvhMotion& motion, std::ostream& stream) {
  std::string text = "HIERARCHY\n";
  std::vector<int> open;  // joints whose block is open, root first
  const auto indent = [&](std::size_t depth) { text.append(depth, '\t'); };
  // Closes the block of the innermost open joint, after its End Site.
  const auto close = [&]() {
    const BvhJoint& joint = motion.joints[open.back()];
    if (joint.has_end_site) {
      indent(open.size());
      text += "End Site\n";
      indent(open.size());
      text += "{\n";
      indent(open.size() + 1);
      text += "OFFSET";
      appendVector(text, joint.end_site);
      text += '\n';
      indent(open.size());
      text += "}\n";
    }
    open.pop_back();
    indent(open.size());
    text += "}\n";
  };
  for (int index = 0; index < motion.numJoints(); ++index) {
    const BvhJoint& joint = motion.joints[index];
    while (!open.empty() && open.back() != joint.parent) close();
    indent(open.size());
    text += (index == 0 ? "ROOT " : "JOINT ") + joint.name + '\n';
    indent(open.size());
    text += "{\n";
    open.push_back(index);
    indent(open.size());
    text += "OFFSET";
    appendVector(text, joint.offset);
    text += '\n';
    indent(open.size());
    text += "CHANNELS " + std::to_string(joint.channels.size());
    for (BvhChannel channel : joint.channels) {
      text += ' ';
      text += bvhChannelName(channel);
    }
    text += '\n';
    flush(stream, text, false);
  }
  while (!open.empty()) close();
  text += "MOTION\nFrames: " + std::to_string(motion.frames.rows()) + "\nFrame Time: ";
  appendNumber(text, motion.frame_time);
  text += '\n';
  for (Eigen::Index row = 0; row < motion.frames.rows(); ++row) {
    for (Eigen::Index column = 0; column < motion.frames.cols(); ++column) {
      if (column > 0) text += ' ';
      appendNumber(text, motion.frames(row, column));
    }
    text += '\n';
    flush(stream, text, false);
  }
  flush(stream, text, true);
}

}  // namespace

void writeBvh(const BvhMotion& motion, const std::string& path) {
  checkWritable(motion, path);
  writeFileAtomically(path, [&](std::ostream& stream) { writeContent(motion, stream); });
}

}  // namespace humanfit
