#pragma once
// Retargeting motion capture (BVH) onto a body model with named joints.
//
// A SkeletonMap pairs model joints with the BVH joints that drive them (the model's
// `calf_l` with the BVH's `LeftKnee`), says which pairs are at the same anatomical place,
// and how the BVH's axes and units turn into humanfit's (metres, +Y up, facing +Z, the
// body's left +X).
//
// Method, per frame (all source quantities first turned into humanfit's frame):
//  1. Shape, once per file: the betas whose bone lengths between same-place joints match
//     the BVH rest skeleton's (Gauss-Newton on sum (|J_c(b) - J_a(b)| - L_ca)^2 + w^2 |b|^2;
//     lengths, unlike positions, do not depend on the rest posture).
//  2. World rotation of each mapped model joint k, from the root down:
//       W_k = C(frame) G_d A_k,
//     G_d the BVH world rotation of k's driver (SkeletonMapJoint::driver). For a joint
//     with one mapped child that is aligned to its bone, A_k is the rest alignment (the
//     smallest rotation taking the model's rest bone onto the BVH's rest bone: an A-pose
//     against CMU's arms-down pose) and C the smallest rotation that then puts the model's
//     bone along the BVH's posed bone (so the driver's twist is kept). Otherwise (the
//     pelvis, the chest and the hands, whose several children give no common direction
//     across skeletons, leaves such as the balls of the feet and the head, and segments not
//     aligned to their bone) A_k = C = I, and the joint keeps its BVH rotation relative to
//     its mapped ancestor's driver, turned by that ancestor's A:
//       W_k = W_a A_a^T (G_a^T G_d) A_a,
//     so a hand below a forearm turned from CMU's hanging rest onto the model's A-pose
//     keeps the BVH's wrist bend, not its world rotation. The root copies its driver's
//     rotation. Joints without a mapped counterpart keep zero local rotation.
//  3. Local pose p_k = log(W_parent^T W_k) (each joint's excess over the model's joint
//     limits is reported), then refined: pose and translation fitted so that the posed
//     same-place joints reach the BVH's (least squares, Ceres), held near the analytic pose
//     (which fixes bone twist, invisible to joint positions) and inside the joint limits.
// The reported error is the distance between each posed same-place model joint and its
// BVH joint, after the clamp: what the retargeted body really does.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/bvh.h"
#include "humanfit/bodymodel/forward.h"

namespace humanfit {

namespace detail {
class JointPositionFit;
}

// One model joint driven by a BVH joint.
struct SkeletonMapJoint {
  std::string model_joint;
  std::string bvh_joint;
  // The BVH joint whose world rotation the model joint copies; empty: the BVH parent of
  // the mapped child's BVH joint when the model joint has one mapped child (the joint that
  // moves the segment), else bvh_joint itself.
  std::string driver;
  // Whether the two joints are at the same anatomical place: only such joints are fitted
  // to and counted in the errors. Skeletons differ most along the spine (CMU's lower back
  // sits at its hips).
  bool same_place = true;
  // For a joint with one mapped child: turn the model's rest bone onto the BVH's rest bone
  // (rest poses that differ: an A-pose against arms hanging down) and, in each frame, onto
  // the BVH's posed bone. false: copy the driver's rotation change from its rest as it is
  // (for segments whose rest directions differ by definition, not by posture).
  bool align_to_bone = true;
};

struct SkeletonMap {
  std::string name;                      // "makehuman-default", "cmu", or the map file's name
  std::vector<SkeletonMapJoint> joints;  // each model joint and each BVH joint at most once
  // humanfit axes from the BVH's: v_humanfit = metres_per_unit * to_humanfit * v_bvh.
  Eigen::Matrix3d to_humanfit = Eigen::Matrix3d::Identity();
  double metres_per_unit = 1.0;
};

// The map for the default model from MakeHuman's `default` skeleton (the poses in
// makehuman/poses/bvh: Z up, facing -Y, decimetres).
SkeletonMap makeHumanDefaultSkeletonMap();
// The map for the default model from the CMU motion-capture skeleton (Y up, facing +Z, in
// the database's unit of 0.056444 m).
SkeletonMap cmuSkeletonMap();
// The map of a BVH whose joints carry the model's own joint names (bodyMotionToBvh's
// files): every joint at the same place, metres, humanfit's axes.
SkeletonMap sameNamesSkeletonMap(const BodyModel& model);
// The built-in map whose BVH joints the file has (all of them): the model's own names,
// MakeHuman's default skeleton, CMU's; else throws an Error saying to give a map file
// (readSkeletonMap). `source` names the BVH in the message.
SkeletonMap builtinSkeletonMap(const BodyModel& model, const BvhMotion& motion, const std::string& source);

// A map file (JSON), for other skeletons and other models (an SMPL-family model):
//   {"joints": {"<model joint>": "<BVH joint>", ...},   (or, for one joint, an object
//                {"joint": "<BVH joint>", "driver": "<BVH joint>", "same_place": false,
//                 "align_to_bone": false}: the fields of SkeletonMapJoint)
//    "up": "+Y", "forward": "+Z",      (the BVH's up and facing axes: +X -X +Y -Y +Z -Z)
//    "metres_per_unit": 0.01}
// Throws humanfit::Error naming the file and the key at fault.
SkeletonMap readSkeletonMap(const std::string& path);
SkeletonMap parseSkeletonMap(const std::string& text, const std::string& source);

// readSkeletonMap(map_path) when map_path is not empty, else builtinSkeletonMap(model,
// motion, source): what the commands taking --bvh [--joint-map] use.
SkeletonMap skeletonMapFor(const BodyModel& model, const BvhMotion& motion, const std::string& source,
                           const std::string& map_path);

struct RetargetOptions {
  // Fit the model's shape (its first `shape_components` betas) to the BVH's bone lengths;
  // false keeps the mean shape (zero betas).
  bool fit_shape = true;
  int shape_components = 20;
  // Weight of the shape prior in that fit, metres of bone length per beta: the betas stay
  // plausible where the bone lengths do not determine them.
  double shape_weight = 0.005;
  // Refine each frame's analytic pose by fitting the posed joints to the BVH's (pose and
  // translation; bone twist and joints without a counterpart stay near the analytic pose).
  bool fit_joint_positions = true;
  // How firmly the refinement keeps the analytic rotation of the joints that are not at
  // the same place as a BVH joint (driven by one elsewhere, as CMU's trunk, or not mapped,
  // as the model's spine_02 for CMU), metres per radian; the same-place joints are held at
  // 0.01 m/rad. Reaching CMU's shoulders, which sit at the base of its neck, would
  // otherwise bend the model's spine by 25 to 60 degrees.
  double driven_joint_weight = 0.1;
  // Keep the pose inside defaultJointLimits(model): a soft term in the refinement, then a
  // clamp; false leaves the pose as retargeted.
  bool clamp_to_joint_limits = true;
  // Joints whose analytic rotation exceeds the limits by more than this (radians) are
  // reported in RetargetedFrame::clamped_joints.
  double reported_excess = 0.01;
};

// Checks shape_components >= 0 and that shape_weight, driven_joint_weight and
// reported_excess are finite and >= 0; throws humanfit::Error naming the field.
// BvhRetargeter's constructor calls it.
void validateRetargetOptions(const RetargetOptions& options);

struct RetargetedFrame {
  BodyParameters parameters;  // shape, pose, translation (metres); scale 1
  // Joints whose analytic rotation (what the BVH asks for) was outside the joint limits by
  // more than RetargetOptions::reported_excess, with the largest excess along any of the
  // joint frame's axes (radians). The returned pose is inside the limits.
  std::vector<std::pair<std::string, double>> clamped_joints;
  // Distances (metres) between each same-place model joint, posed, and its BVH joint, in
  // the order of BvhRetargeter::comparedJoints().
  Eigen::VectorXd joint_errors;
  double meanJointError() const;
  double maxJointError() const;
};

// Retargets the frames of one BVH motion; the per-file work (map check, shape, rest
// alignment) is done once, in the constructor. The model must outlive the retargeter; the
// motion is copied.
class BvhRetargeter {
 public:
  // Throws humanfit::Error when a map names a joint the model or the motion does not have,
  // names one twice, or leaves the model's root unmapped.
  BvhRetargeter(const BodyModel& model, const BvhMotion& motion, SkeletonMap map, const RetargetOptions& options = {});

  RetargetedFrame retarget(int frame) const;

  const SkeletonMap& map() const { return map_; }
  // Names of the same-place model joints, the order of RetargetedFrame::joint_errors.
  std::vector<std::string> comparedJoints() const;
  const Eigen::VectorXd& shape() const { return shape_; }
  // The BVH's joint positions in a frame, in humanfit's frame and metres; #BVH joints by 3.
  Points sourceJointPositions(int frame) const;

 private:
  struct MappedJoint {
    int model_joint;
    int source_joint;
    int driver;  // BVH joint whose world rotation is copied
    bool same_place;
    bool align_to_bone;                // with one mapped child only
    std::vector<int> mapped_children;  // indices into joints_ of mapped model descendants
    Eigen::Matrix3d rest_alignment;    // A_k
  };

  // Step 1: shape_ from the BVH rest skeleton's bone lengths.
  void fitShapeToBoneLengths(const Points& rest_source);
  // A_k for the current shape_, from the BVH rest positions (humanfit frame).
  void computeRestAlignments(const Points& rest_source);
  // Whether the joint turns onto its one mapped child's bone.
  bool alignsToBone(const MappedJoint& joint) const;
  // Step 2 of the method: the pose from BVH positions and world rotations (humanfit frame).
  Eigen::VectorXd analyticPose(const Points& positions, const std::vector<Eigen::Matrix3d>& rotations) const;
  // The translation putting the posed mapped joints on the BVH's on average.
  Eigen::Vector3d meanOffset(const Points& source_positions, const Eigen::VectorXd& pose) const;
  std::vector<int> comparedModelJoints() const;                // same-place model joints
  Points sourceTargets(const Points& source_positions) const;  // their BVH joints' positions

  const BodyModel& model_;
  BvhMotion motion_;
  SkeletonMap map_;
  RetargetOptions options_;
  Eigen::VectorXd shape_;
  std::shared_ptr<const detail::JointPositionFit> fit_;
  Points rest_joints_;               // model rest joints at shape_
  std::vector<MappedJoint> joints_;  // the map's joints, parents before children
  std::vector<int> mapped_index_;    // model joint -> index into joints_, or -1
};

}  // namespace humanfit
