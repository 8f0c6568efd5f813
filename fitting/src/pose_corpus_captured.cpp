// The corpus' motion-capture poses (pose_corpus.h, capturedPoses).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "humanfit/bodymodel/bvh.h"
#include "humanfit/bodymodel/retarget.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/pose_corpus.h"

namespace humanfit {
namespace {

// The .bvh files of `folder` in name order; none when it does not exist.
std::vector<std::filesystem::path> bvhFiles(const std::string& folder) {
  std::vector<std::filesystem::path> files;
  if (folder.empty() || !std::filesystem::is_directory(folder)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The root rotation without its heading: R_y(-yaw) R, yaw the angle about +Y of the body's
// forward axis (R z) projected on the floor.
Eigen::Vector3d withoutHeading(const Eigen::Vector3d& root) {
  const Eigen::Matrix3d rotation = axisAngleToRotation(root.data());
  const Eigen::Vector3d forward = rotation * Eigen::Vector3d::UnitZ();
  const double yaw = std::atan2(forward.x(), forward.z());
  const Eigen::AngleAxisd level(Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitY()).toRotationMatrix() * rotation);
  return level.angle() * level.axis();
}

CorpusPose retargetedPose(const BvhRetargeter& retargeter, int frame, std::string name, std::string family) {
  Eigen::VectorXd pose = retargeter.retarget(frame).parameters.pose;
  pose.head<3>() = withoutHeading(pose.head<3>());
  return {std::move(name), std::move(family), std::move(pose)};
}

}  // namespace

std::vector<CorpusPose> capturedPoses(const BodyModel& model, const std::string& makehuman_poses,
                                      const std::string& cmu_takes, int frames_per_take, uint64_t seed) {
  if (frames_per_take < 0) throw Error("capturedPoses: frames_per_take must be 0 or more");
  std::vector<CorpusPose> poses;
  for (const std::filesystem::path& file : bvhFiles(makehuman_poses)) {
    const BvhMotion motion = readBvh(file.string());
    const BvhRetargeter retargeter(model, motion, builtinSkeletonMap(model, motion, file.string()));
    poses.push_back(retargetedPose(retargeter, 0, "bvh/" + file.stem().string(), "makehuman"));
  }
  std::mt19937_64 random(seed);
  for (const std::filesystem::path& file : bvhFiles(cmu_takes)) {
    if (frames_per_take == 0) break;
    const BvhMotion motion = readBvh(file.string());
    const BvhRetargeter retargeter(model, motion, builtinSkeletonMap(model, motion, file.string()));
    const int frames = motion.numFrames();
    for (int part = 0; part < frames_per_take && part < frames; ++part) {
      const int first = static_cast<int>(static_cast<long long>(frames) * part / frames_per_take);
      const int last =
          std::max(first, static_cast<int>(static_cast<long long>(frames) * (part + 1) / frames_per_take) - 1);
      const int frame = std::uniform_int_distribution<int>(first, last)(random);
      poses.push_back(
          retargetedPose(retargeter, frame, "cmu/" + file.stem().string() + "@f" + std::to_string(frame), "cmu"));
    }
  }
  return poses;
}

}  // namespace humanfit
