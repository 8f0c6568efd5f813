// The pose families of the corpus (pose_corpus.h): a base pose per family, written with
// the joint names of the default model, plus random variation, clamped into the joint
// limits.
//
// Sign conventions (bodymodel/src/pose_prior_defaults.cpp): the body faces +Z, +Y is up,
// its left is +X. About X: bending the spine or the head forwards and tilting the whole
// body forwards are +X, lifting a thigh forwards is -X, dorsiflexing a foot or the toes
// (toes up) is -X. About Z: raising the left arm sideways is +Z, the right -Z; spreading
// the left thigh outwards is +Z, the right -Z; bending the trunk to its left is -Z. The
// knees and elbows are set in their hinge frames (flexion, twist, side): knee flexion
// 0..2.5 rad; the rest elbow is bent about 0.73 rad, so elbow "flexion" -0.73 is a straight
// arm. A left-side value (x, y, z) mirrors to (x, -y, -z) on the right; hinge values are
// the same on both sides.
//
// The arms are set by the world direction of the upper arm (elevation above horizontal,
// azimuth from sideways towards the front): the minimal rotation taking the bone's current
// direction (parents included) there.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/pose_corpus.h"

namespace humanfit {
namespace {

constexpr double kPi = M_PI;
double degrees(double value) { return value * kPi / 180.0; }

Eigen::Matrix3d rotationOf(const Eigen::Vector3d& axis_angle) { return axisAngleToRotation(axis_angle.data()); }

Eigen::Vector3d axisAngleOf(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd angle_axis{Eigen::Quaterniond(rotation)};
  return angle_axis.angle() * angle_axis.axis();
}

Eigen::Matrix3d aboutX(double angle) { return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d aboutZ(double angle) { return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Builds one pose: every non-root joint starts from randomPlausibleBody's small random
// angles, the family overwrites the joints it names, and finish() clamps into the limits.
class PoseBuilder {
 public:
  PoseBuilder(const BodyModel& model, const JointLimits& limits, const GaussianPosePrior& prior,
              const Points& rest_joints, std::mt19937_64& random)
      : model_(model), limits_(limits), rest_joints_(rest_joints), random_(random) {
    pose_ = Eigen::VectorXd::Zero(3 * model.numJoints());
    std::normal_distribution<double> normal(0.0, 1.0);
    const Eigen::MatrixXd& information = prior.squareRootInformation();
    for (int k = 1; k < model.numJoints(); ++k) {
      for (int c = 0; c < 3; ++c) {
        const double l = information(3 * k + c, 3 * k + c);
        pose_[3 * k + c] = prior.mean()[3 * k + c] + (l > 0.0 ? 0.5 / l : 0.0) * normal(random_);
      }
    }
  }

  double uniform(double low, double high) { return std::uniform_real_distribution<double>(low, high)(random_); }
  double gauss(double sigma) { return sigma * std::normal_distribution<double>(0.0, 1.0)(random_); }
  bool coin() { return uniform(0.0, 1.0) < 0.5; }

  int joint(const std::string& name) const { return model_.jointIndex(name); }
  Eigen::Vector3d get(const std::string& name) const { return pose_.segment<3>(3 * joint(name)); }

  // Axis-angle in the joint's world-aligned rest frame.
  void set(const std::string& name, const Eigen::Vector3d& value) { pose_.segment<3>(3 * joint(name)) = value; }
  void set(const std::string& name, double x, double y, double z) { set(name, Eigen::Vector3d(x, y, z)); }
  // side +1: "<base>_l" gets (x, y, z); side -1: "<base>_r" gets the mirror (x, -y, -z).
  void setSide(const std::string& base, int side, double x, double y, double z) {
    set(base + (side > 0 ? "_l" : "_r"), x, side * y, side * z);
  }
  // Knees and elbows: (flexion, twist, side play) along the joint's limit frame.
  void setHinge(const std::string& name, double flexion, double twist = 0.0, double play = 0.0) {
    set(name, limits_.frames()[joint(name)] * Eigen::Vector3d(flexion, twist, play));
  }
  void setHingeSide(const std::string& base, int side, double flexion, double twist = 0.0, double play = 0.0) {
    setHinge(base + (side > 0 ? "_l" : "_r"), flexion, twist, play);
  }
  void setRoot(const Eigen::Matrix3d& rotation) { pose_.segment<3>(0) = axisAngleOf(rotation); }

  // The world rotation of a joint's frame (the chain of its ancestors' and its own local
  // rotations), from the values set so far.
  Eigen::Matrix3d worldRotation(int k) const {
    Eigen::Matrix3d rotation = rotationOf(pose_.segment<3>(3 * k));
    for (int p = model_.parents[k]; p >= 0; p = model_.parents[p])
      rotation = rotationOf(pose_.segment<3>(3 * p)) * rotation;
    return rotation;
  }

  // Turns joint `name` so that the bone to `child` points along `direction` (world, or the
  // root's frame when in_body_frame), by the minimal rotation from where it points now.
  void pointBone(const std::string& name, const std::string& child, Eigen::Vector3d direction, bool in_body_frame) {
    const int k = joint(name);
    const int c = joint(child);
    if (in_body_frame) direction = rotationOf(pose_.segment<3>(0)) * direction;
    const Eigen::Matrix3d parent =
        model_.parents[k] >= 0 ? worldRotation(model_.parents[k]) : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d rest_bone = (rest_joints_.row(c) - rest_joints_.row(k)).transpose();
    const Eigen::Matrix3d world = parent * rotationOf(pose_.segment<3>(3 * k));
    const Eigen::Vector3d now = world * rest_bone;
    const Eigen::Matrix3d turn = Eigen::Quaterniond::FromTwoVectors(now, direction.normalized()).toRotationMatrix();
    // New world rotation turn * world = parent * local.
    set(name, axisAngleOf(parent.transpose() * turn * world));
  }

  // The upper arm of `side` (+1 left, -1 right) along elevation (above horizontal) and
  // azimuth (from sideways, positive towards the front), radians.
  void pointArm(int side, double elevation, double azimuth, bool in_body_frame = false) {
    const Eigen::Vector3d direction(side * std::cos(elevation) * std::cos(azimuth), std::sin(elevation),
                                    std::cos(elevation) * std::sin(azimuth));
    const std::string suffix = side > 0 ? "_l" : "_r";
    pointBone("upperarm" + suffix, "lowerarm" + suffix, direction, in_body_frame);
  }

  Eigen::VectorXd finish() const {
    Eigen::VectorXd pose = pose_;
    for (int k = 1; k < model_.numJoints(); ++k) {
      const Eigen::Matrix3d& frame = limits_.frames()[k];
      const Eigen::Vector3d along = frame.transpose() * pose.segment<3>(3 * k);
      const Eigen::Vector3d clamped =
          along.cwiseMax(limits_.lower().segment<3>(3 * k)).cwiseMin(limits_.upper().segment<3>(3 * k));
      pose.segment<3>(3 * k) = frame * clamped;
    }
    return pose;
  }

 private:
  const BodyModel& model_;
  const JointLimits& limits_;
  const Points& rest_joints_;
  std::mt19937_64& random_;
  Eigen::VectorXd pose_;
};

// An elbow nearly straight: the rest elbow is bent by about 0.73 rad.
constexpr double kStraightElbow = -0.73;

void armsOverhead(PoseBuilder& b, int) {
  b.set("spine_03", b.uniform(-0.15, 0.05), b.gauss(0.05), b.gauss(0.05));
  for (int side : {1, -1}) {
    b.setSide("clavicle", side, b.gauss(0.05), 0.0, b.uniform(0.0, 0.3));
    b.pointArm(side, degrees(b.uniform(68.0, 92.0)), degrees(b.uniform(-20.0, 45.0)));
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 0.45), b.uniform(-0.5, 0.5));
  }
}

// Thighs, knees and feet of a squatting leg with the pelvis tilted forwards by `tilt`: the
// thigh at `thigh_world` about X (world), the knee at `knee`, the foot turned to
// `foot_world` (0 flat).
void squatLeg(PoseBuilder& b, int side, double tilt, double thigh_world, double knee, double foot_world,
              double spread) {
  const double thigh = thigh_world - tilt;
  b.setSide("thigh", side, thigh, b.uniform(-0.2, 0.2), spread);
  b.setHingeSide("calf", side, knee);
  b.setSide("foot", side, foot_world - (thigh_world + knee), b.gauss(0.05), b.gauss(0.05));
}

// The trunk of a squatting pose bent forwards on top of the pelvis tilt: each spine joint
// by a uniform [lowest, highest] about X, the neck turned back by neck_share of the total
// so the head looks ahead.
void bendTrunkForward(PoseBuilder& b, double tilt, double lowest, double highest, double neck_share) {
  double trunk = tilt;
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) {
    const double bend = b.uniform(lowest, highest);
    trunk += bend;
    b.set(spine, bend, b.gauss(0.05), b.gauss(0.05));
  }
  b.set("neck_01", -neck_share * trunk, b.gauss(0.1), b.gauss(0.05));
}

void deepSquat(PoseBuilder& b, int) {
  const double tilt = b.uniform(0.1, 0.35);
  b.setRoot(aboutX(tilt));
  for (int side : {1, -1}) {
    squatLeg(b, side, tilt, -b.uniform(1.65, 1.95), b.uniform(2.2, 2.45), b.gauss(0.05), b.uniform(0.1, 0.4));
  }
  bendTrunkForward(b, tilt, 0.05, 0.25, 0.6);
  for (int side : {1, -1}) {
    b.pointArm(side, degrees(b.uniform(-25.0, 15.0)), degrees(b.uniform(55.0, 90.0)));
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 0.8), b.uniform(-0.5, 0.5));
  }
}

void sitting(PoseBuilder& b, int) {
  const double tilt = b.uniform(-0.15, 0.1);
  b.setRoot(aboutX(tilt));
  for (int side : {1, -1}) {
    const double thigh_world = -kPi / 2 + b.uniform(-0.15, 0.15);
    const double shin_world = b.uniform(-0.3, 0.35);  // 0: shin vertical; > 0: feet tucked back
    b.setSide("thigh", side, thigh_world - tilt, b.uniform(-0.2, 0.2), b.uniform(-0.05, 0.3));
    b.setHingeSide("calf", side, shin_world - thigh_world);
    b.setSide("foot", side, -shin_world + b.gauss(0.1), b.gauss(0.05), b.gauss(0.05));
  }
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) {
    b.set(spine, b.uniform(-0.1, 0.2), b.gauss(0.08), b.gauss(0.05));
  }
  for (int side : {1, -1}) {
    b.pointArm(side, degrees(b.uniform(-75.0, -45.0)), degrees(b.uniform(30.0, 80.0)));
    b.setHingeSide("lowerarm", side, b.uniform(0.0, 1.0), b.uniform(-0.5, 0.5));
  }
}

void kneeling(PoseBuilder& b, int) {
  // Thighs from upright (0) to leaning the hips back towards the heels (-0.6), shins lying
  // on the floor behind the knees.
  const double tilt = b.uniform(-0.1, 0.2);
  b.setRoot(aboutX(tilt));
  const bool toes_tucked = b.coin();
  for (int side : {1, -1}) {
    const double thigh_world = -b.uniform(0.0, 0.6) + b.gauss(0.05);
    // Shins from the knee on the floor back to the ankle (pi/2: horizontal; more: the
    // ankle higher): raised by the upright foot (about 10 degrees) with the toes tucked,
    // nearly horizontal on the instep.
    const double shin_world = kPi / 2 + (toes_tucked ? b.uniform(0.1, 0.3) : b.uniform(0.0, 0.12));
    b.setSide("thigh", side, thigh_world - tilt, b.uniform(-0.15, 0.15), b.uniform(-0.05, 0.2));
    b.setHingeSide("calf", side, shin_world - thigh_world);
    if (toes_tucked) {
      // The foot upright on its toes (sole facing back), the toes bent forwards under it.
      b.setSide("foot", side, kPi / 2 - shin_world + b.gauss(0.1), b.gauss(0.05), b.gauss(0.05));
      b.setSide("ball", side, -b.uniform(0.4, 0.8), 0.0, 0.0);
    } else {
      // The instep towards the floor as far as the ankle's limit allows, the toes curled
      // back along the floor.
      b.setSide("foot", side, b.uniform(0.65, 0.8), b.gauss(0.05), b.gauss(0.05));
      b.setSide("ball", side, b.uniform(0.4, 0.6), 0.0, 0.0);
    }
  }
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) {
    b.set(spine, b.uniform(-0.1, 0.2), b.gauss(0.08), b.gauss(0.05));
  }
  for (int side : {1, -1}) {
    b.pointArm(side, degrees(b.uniform(-85.0, -40.0)), degrees(b.uniform(0.0, 60.0)));
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 1.5), b.uniform(-0.5, 0.5));
  }
}

void crouching(PoseBuilder& b, int) {
  const double tilt = b.uniform(0.1, 0.3);
  b.setRoot(aboutX(tilt));
  for (int side : {1, -1}) {
    const double thigh_world = tilt - b.uniform(1.95, 2.2);
    const double knee = b.uniform(2.3, 2.5);
    const double foot_world = b.uniform(0.5, 0.9);  // heel raised, on the balls of the feet
    squatLeg(b, side, tilt, thigh_world, knee, foot_world, b.uniform(0.0, 0.35));
    b.setSide("ball", side, -foot_world, 0.0, 0.0);  // the toes flat on the floor
  }
  bendTrunkForward(b, tilt, 0.1, 0.3, 0.5);
  for (int side : {1, -1}) {
    b.pointArm(side, degrees(b.uniform(-80.0, -35.0)), degrees(b.uniform(50.0, 90.0)));
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.2, 1.2), b.uniform(-0.5, 0.5));
  }
}

void twisting(PoseBuilder& b, int) {
  const int turn = b.coin() ? 1 : -1;
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) {
    b.set(spine, b.gauss(0.08), turn * b.uniform(0.2, 0.4), b.gauss(0.08));
  }
  b.set("neck_01", b.gauss(0.1), turn * b.uniform(0.0, 0.5), b.gauss(0.05));
  for (int side : {1, -1}) {
    b.setSide("thigh", side, b.uniform(-0.4, 0.3), b.uniform(-0.2, 0.2), b.uniform(0.05, 0.35));
    b.setHingeSide("calf", side, b.uniform(0.0, 0.5));
  }
  // The arm on the side the chest turns away from swings forwards, the other back.
  for (int side : {1, -1}) {
    const double swing = side == turn ? b.uniform(-60.0, 0.0) : b.uniform(40.0, 100.0);
    b.pointArm(side, degrees(b.uniform(-60.0, 10.0)), degrees(swing));
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 1.8), b.uniform(-0.5, 0.5));
  }
}

void oneLegRaised(PoseBuilder& b, int index) {
  const int raised = b.coin() ? 1 : -1;
  const int standing = -raised;
  b.setSide("thigh", standing, b.gauss(0.05), b.gauss(0.1), b.gauss(0.05));
  b.setHingeSide("calf", standing, b.uniform(0.0, 0.15));
  b.setSide("foot", standing, b.gauss(0.05), b.gauss(0.05), b.gauss(0.05));
  switch (index % 3) {
    case 0:  // forwards, knee anywhere from straight to bent
      b.setSide("thigh", raised, -b.uniform(1.0, 2.0), b.uniform(-0.2, 0.2), b.uniform(0.0, 0.3));
      b.setHingeSide("calf", raised, b.uniform(0.0, 2.0));
      break;
    case 1:  // sideways and a little forwards, knee slightly bent
      b.setSide("thigh", raised, -b.uniform(0.3, 0.8), b.uniform(-0.2, 0.2), b.uniform(0.6, 0.9));
      b.setHingeSide("calf", raised, b.uniform(0.3, 1.2));
      break;
    default:  // the foot lifted behind: thigh back, knee bent
      b.setSide("thigh", raised, b.uniform(0.2, 0.6), b.uniform(-0.2, 0.2), b.uniform(0.0, 0.2));
      b.setHingeSide("calf", raised, b.uniform(1.3, 2.2));
      break;
  }
  b.setSide("foot", raised, b.uniform(0.0, 0.7), b.gauss(0.05), b.gauss(0.05));
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) {
    b.set(spine, b.gauss(0.08), b.gauss(0.08), raised * b.uniform(0.0, 0.1));  // lean over the standing leg
  }
  for (int side : {1, -1}) {
    b.pointArm(side, degrees(b.uniform(-20.0, 30.0)), degrees(b.uniform(-10.0, 40.0)));
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 0.8), b.uniform(-0.5, 0.5));
  }
}

// Cycled by index: on the back, the front, the left side, the right side.
void lyingDown(PoseBuilder& b, int index) {
  Eigen::Matrix3d base;
  switch (index % 4) {
    case 0:
      base = aboutX(-kPi / 2);
      break;  // front up, head towards -Z
    case 1:
      base = aboutX(kPi / 2);
      break;  // front down, head towards +Z
    case 2:
      base = aboutZ(-kPi / 2);
      break;  // left side down, head towards +X
    default:
      base = aboutZ(kPi / 2);
      break;  // right side down, head towards -X
  }
  // Off exactly horizontal by up to 10 degrees (a pillow, a slope).
  Eigen::Vector3d tilt_axis(b.uniform(-1.0, 1.0), 0.0, b.uniform(-1.0, 1.0));
  if (tilt_axis.norm() < 1e-6) tilt_axis = Eigen::Vector3d::UnitX();
  const Eigen::Matrix3d tilt = rotationOf(degrees(b.uniform(0.0, 10.0)) * tilt_axis.normalized());
  b.setRoot(tilt * base);
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) {
    b.set(spine, b.uniform(-0.08, 0.08), b.gauss(0.08), b.gauss(0.05));
  }
  // Which side (+1 left, -1 right) lies on the floor; 0 on the back or the front. Limbs
  // are kept off the floor: nothing moves below the body.
  const int variant = index % 4;
  const int lower = variant == 2 ? 1 : variant == 3 ? -1 : 0;
  for (int side : {1, -1}) {
    // Arms (directions in the body's frame) from along the sides to above the head, a
    // little towards the ceiling; on the side reaching forwards, the lower arm in front of
    // the chest.
    if (lower == 0) {
      const double azimuth = variant == 0 ? b.uniform(0.0, 30.0) : -b.uniform(0.0, 30.0);
      b.pointArm(side, degrees(b.uniform(-80.0, 80.0)), degrees(azimuth), true);
    } else if (side == lower) {
      b.pointArm(side, degrees(b.uniform(-60.0, 40.0)), degrees(b.uniform(80.0, 110.0)), true);
    } else {
      b.pointArm(side, degrees(b.uniform(-70.0, 40.0)), degrees(b.uniform(30.0, 120.0)), true);
    }
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 1.2), b.uniform(-0.5, 0.5));
  }
  // One knee bent (on the back: the knee up, the foot on the floor; on the side: the upper
  // leg drawn forwards as in the recovery position; on the front: the thigh on the floor,
  // the foot in the air), or both legs straight.
  const int bent = lower != 0 ? -lower : (b.coin() ? 1 : -1);
  for (int side : {1, -1}) {
    // Spread (abduction, towards the body's outside): never down into the floor.
    const double spread = side == lower ? b.uniform(-0.15, 0.0) : b.uniform(-0.05, 0.3);
    if (side == bent && (lower != 0 || b.coin())) {
      const double thigh = variant == 1 ? b.uniform(0.0, 0.2) : -b.uniform(0.4, 1.3);
      b.setSide("thigh", side, thigh, b.uniform(-0.2, 0.2), spread);
      b.setHingeSide("calf", side, b.uniform(0.6, 1.8));
    } else {
      // Straight: on the back a little lifted, on the front a little raised behind.
      const double thigh = variant == 0   ? b.uniform(-0.2, 0.0)
                           : variant == 1 ? b.uniform(0.0, 0.2)
                                          : b.uniform(-0.2, 0.1);
      b.setSide("thigh", side, thigh, b.uniform(-0.2, 0.2), spread);
      b.setHingeSide("calf", side, b.uniform(0.0, 0.3));
    }
    b.setSide("foot", side, b.uniform(0.0, 0.6), b.gauss(0.1), b.gauss(0.1));
  }
}

void reaching(PoseBuilder& b, int) {
  const int side = b.coin() ? 1 : -1;
  const double azimuth = degrees(b.uniform(0.0, 90.0));  // sideways .. forwards
  const double forwards = std::sin(azimuth);
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) {
    // Lean with the arm: forwards as far as it reaches forwards, sideways otherwise.
    b.set(spine, forwards * b.uniform(0.0, 0.2), side * b.uniform(0.0, 0.15),
          -side * (1.0 - forwards) * b.uniform(0.0, 0.2));
  }
  b.setSide("clavicle", side, b.gauss(0.05), 0.0, b.uniform(0.1, 0.4));
  b.pointArm(side, degrees(b.uniform(15.0, 80.0)), azimuth);
  b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 0.15), b.uniform(-0.5, 0.5));
  b.setSide("hand", side, b.gauss(0.2), b.gauss(0.2), b.gauss(0.2));
  // The other arm anywhere from hanging to half raised.
  b.pointArm(-side, degrees(b.uniform(-80.0, 0.0)), degrees(b.uniform(-30.0, 80.0)));
  b.setHingeSide("lowerarm", -side, kStraightElbow + b.uniform(0.0, 1.5), b.uniform(-0.5, 0.5));
  if (b.coin()) {  // on tiptoe
    const double toe = b.uniform(0.3, 0.7);
    for (int s : {1, -1}) {
      b.setSide("foot", s, toe, b.gauss(0.05), b.gauss(0.05));
      b.setSide("ball", s, -toe, 0.0, 0.0);
    }
  }
}

void tPose(PoseBuilder& b, int) {
  for (int side : {1, -1}) {
    b.setSide("clavicle", side, b.gauss(0.03), b.gauss(0.03), b.gauss(0.03));
    b.pointArm(side, degrees(std::clamp(b.gauss(4.0), -8.0, 8.0)), degrees(std::clamp(b.gauss(6.0), -12.0, 12.0)));
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 0.12), b.uniform(-0.6, 0.6));
    b.setSide("hand", side, b.gauss(0.1), b.gauss(0.1), b.gauss(0.1));
    b.setSide("thigh", side, b.gauss(0.05), b.gauss(0.1), b.uniform(0.0, 0.2));
    b.setHingeSide("calf", side, b.uniform(0.0, 0.1));
  }
}

void jumping(PoseBuilder& b, int) {
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) {
    b.set(spine, b.uniform(-0.15, 0.1), b.gauss(0.05), b.gauss(0.05));
  }
  const double thigh = -b.uniform(1.2, 1.9);
  for (int side : {1, -1}) {
    b.setSide("thigh", side, thigh + b.gauss(0.1), b.uniform(-0.2, 0.2), b.uniform(0.0, 0.3));
    b.setHingeSide("calf", side, b.uniform(1.3, 2.3));
    b.setSide("foot", side, b.uniform(0.3, 0.8), b.gauss(0.05), b.gauss(0.05));  // feet pointed
    b.pointArm(side, degrees(b.uniform(45.0, 90.0)), degrees(b.uniform(-10.0, 80.0)));
    b.setHingeSide("lowerarm", side, kStraightElbow + b.uniform(0.0, 0.5), b.uniform(-0.5, 0.5));
  }
}

struct Family {
  const char* name;
  std::function<void(PoseBuilder&, int)> build;
};

const std::vector<Family>& families() {
  static const std::vector<Family> all = {
      {"arms_overhead", armsOverhead},
      {"deep_squat", deepSquat},
      {"sitting", sitting},
      {"kneeling", kneeling},
      {"crouching", crouching},
      {"twisting", twisting},
      {"one_leg_raised", oneLegRaised},
      {"lying_down", lyingDown},
      {"reaching", reaching},
      {"t_pose", tPose},
      {"jumping", jumping},
  };
  return all;
}

}  // namespace

const std::vector<std::string>& corpusPoseFamilies() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const Family& family : families()) out.push_back(family.name);
    return out;
  }();
  return names;
}

std::vector<CorpusPose> wideRandomPoses(const BodyModel& model, int per_family, uint64_t seed) {
  if (per_family < 0) throw Error("wideRandomPoses: per_family must be >= 0 (got " + std::to_string(per_family) + ")");
  const GaussianPosePrior prior = defaultPosePrior(model);
  const JointLimits limits = defaultJointLimits(model);
  const Points rest_joints = model.joint_regressor * model.template_vertices;
  std::vector<CorpusPose> poses;
  std::mt19937_64 random(seed);
  for (const Family& family : families()) {
    for (int i = 0; i < per_family; ++i) {
      PoseBuilder builder(model, limits, prior, rest_joints, random);
      family.build(builder, i);
      poses.push_back({std::string(family.name) + "-" + std::to_string(i), family.name, builder.finish()});
    }
  }
  return poses;
}

}  // namespace humanfit
