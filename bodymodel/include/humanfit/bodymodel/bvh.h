#pragma once
// BVH (Biovision Hierarchy) motion capture files: a strict reader, a writer that reads back
// exactly, and forward kinematics of the skeleton in any frame.
//
// Lengths stay in the file's own units and axes (CMU takes: Y up, the database's unit;
// MakeHuman's poses: Z up, decimetres); nothing is converted to metres or +Y up here.
// Rotation channels are in degrees, as in the file.
//
// Kinematics conventions (bvhLocalRotation, bvhLocalTranslation):
//   - a joint's local rotation is the product of its rotation channels in file order,
//     R = R_axis1(a1) R_axis2(a2) R_axis3(a3), applied to column vectors ("Zrotation
//     Xrotation Yrotation" gives R = Rz Rx Ry);
//   - a joint's local translation is its OFFSET plus its position channels (an axis without
//     a position channel adds nothing). For a root with OFFSET 0 (CMU) this is the channels
//     themselves. MakeHuman's poses write displacements from the rest skeleton there: under
//     1e-4 for every non-root joint (replacing the OFFSET would collapse fight01, whose 163
//     joints all have position channels, onto its root), and for the root a vertical value
//     that stands the standing poses on the rest skeleton's floor only when added.
//   - world transform G_j = G_parent(j) [R_j | t_j]; the root's parent is the identity.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace humanfit {

// The six kinds of BVH channel.
enum class BvhChannel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

// The channel's name as written in files ("Xposition", ..., "Zrotation").
const char* bvhChannelName(BvhChannel channel);

// True for Xposition, Yposition, Zposition.
bool isBvhPositionChannel(BvhChannel channel);

// The axis (0 = X, 1 = Y, 2 = Z) a channel moves or rotates along.
int bvhChannelAxis(BvhChannel channel);

// The most nested blocks ('{' ... '}', End Sites included) the reader accepts and the
// writer writes.
constexpr int kBvhMaxNesting = 1000;

// One joint (ROOT or JOINT) of the hierarchy.
struct BvhJoint {
  std::string name;  // unique, non-empty, no surrounding white space
  int parent = -1;   // index into BvhMotion::joints, -1 for the root; parents come before children
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();    // OFFSET, in the file's units, in the parent's frame
  std::vector<BvhChannel> channels;                    // in file order, 0..6, each kind at most once
  int first_channel = 0;                               // column of its first channel in BvhMotion::frames
  bool has_end_site = false;                           // whether the joint has an End Site block
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();  // End Site OFFSET, in the joint's frame
};

// A whole file: the skeleton and the motion.
// Joints are in the file's (depth-first) order: joint 0 is the root and each joint's
// channels follow those of the joints before it.
struct BvhMotion {
  std::vector<BvhJoint> joints;
  double frame_time = 0;   // seconds per frame
  Eigen::MatrixXd frames;  // #frames by #channels, values as in the file (rotations in degrees)

  int numFrames() const;    // rows of `frames`
  int numJoints() const;    // size of `joints`
  int numChannels() const;  // channels of all joints together
  // The index of the joint named `name`; throws humanfit::Error listing a few known names
  // when there is none.
  int jointIndex(const std::string& name) const;
};

// Reads the BVH file `path`. Strict: throws humanfit::Error "<path>: line <n>: <what was
// expected and what was found>" for anything that is not a well-formed BVH file (one ROOT,
// OFFSET of 3 finite numbers, CHANNELS n with exactly n distinct names (n <= 6), balanced
// braces at most kBvhMaxNesting deep, End Sites with an OFFSET only, unique joint names,
// MOTION, "Frames: N" (N >= 0), "Frame Time: t" (finite, > 0), then exactly N * #channels
// finite numbers separated by white space, in any line layout, and nothing after them).
// CRLF line endings and tabs are accepted; a joint's name is the rest of its line, trimmed.
// A frame count the rest of the file cannot hold (each value takes at least 2 bytes) is
// refused without allocating the frames, naming the frame where the values end.
BvhMotion readBvh(const std::string& path);

// The same from the text of a file; `source` names it in error messages.
BvhMotion parseBvh(const std::string& text, const std::string& source);

// Writes `motion` to `path` atomically (core/atomic_file.h), tab-indented, one frame per
// line, every number in the shortest form that reads back exactly, so readBvh() returns
// identical joints, channels, offsets and frames. Throws humanfit::Error, before anything is
// written, when the motion could not be read back as it is: no joints, joints not in
// depth-first order, first_channel not the running channel count, `frames` not #channels
// wide, a repeated or invalid name, more than 6 or repeated channels, a non-finite value,
// nesting deeper than kBvhMaxNesting, or frame_time not finite and > 0.
void writeBvh(const BvhMotion& motion, const std::string& path);

// Local rotation of joint `joint` in frame `frame` (0-based): the product of its rotation
// channels in file order, degrees -> radians (see the conventions above); the identity when
// it has none. Throws humanfit::Error when the frame or joint is out of range.
Eigen::Matrix3d bvhLocalRotation(const BvhMotion& motion, int frame, int joint);

// Local translation of joint `joint` in frame `frame`, in the file's units: its OFFSET plus
// its position channels (see the conventions above). Throws like bvhLocalRotation().
Eigen::Vector3d bvhLocalTranslation(const BvhMotion& motion, int frame, int joint);

// The skeleton in one pose, in world (file) coordinates and units.
struct BvhSkeletonPose {
  std::vector<Eigen::Matrix3d> world_rotations;                         // per joint
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> positions;  // #joints by 3, world, file units
  // #joints by 3: each joint's End Site in world coordinates; rows of joints without an
  // End Site repeat the joint's position.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> end_sites;
};

// World pose of frame `frame` (0-based): G_j = G_parent [R_j | t_j] with R_j, t_j from
// bvhLocalRotation() and bvhLocalTranslation(). Throws humanfit::Error when `frame` is out
// of range or the motion is inconsistent (a parent after its child, channels beyond
// `frames`).
BvhSkeletonPose bvhForwardKinematics(const BvhMotion& motion, int frame);

// The rest skeleton: all rotations zero and translations = OFFSETs (position channels
// ignored), so positions are the OFFSETs accumulated along each chain.
BvhSkeletonPose bvhRestPose(const BvhMotion& motion);

}  // namespace humanfit
