// Built-in skeleton maps (model joint <-> BVH joint) and the map file reader.
//
// MakeHuman's default skeleton: each game_engine bone head coincides (to 0.1 mm) with the
// head of the named bone of the `default` rig (rig.default.json) on the base mesh, but for
// the balls of the feet (2.3 cm from the middle toe's base). CMU's skeleton (the
// "3dsMax-friendly" conversion of the database) is defined otherwise along the trunk: see
// cmuSkeletonMap.
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "humanfit/bodymodel/retarget.h"
#include "humanfit/core/axis.h"
#include "humanfit/bodymodel/internal/json_document.h"
#include "humanfit/core/error.h"

namespace humanfit {
namespace {

using Joints = std::vector<SkeletonMapJoint>;

// Appends `joint` for both sides: its names hold "{side}" where the model's "l"/"r" and
// the BVH's left/right spelling go.
void addBothSides(Joints& joints, const SkeletonMapJoint& joint, const std::string& source_left,
                  const std::string& source_right) {
  const auto spell = [](std::string text, const std::string& side) {
    const std::size_t at = text.find("{side}");
    if (at != std::string::npos) text.replace(at, 6, side);
    return text;
  };
  for (const auto& [model_side, source_side] :
       {std::pair(std::string("l"), source_left), std::pair(std::string("r"), source_right)}) {
    SkeletonMapJoint sided = joint;
    sided.model_joint = spell(joint.model_joint, model_side);
    sided.bvh_joint = spell(joint.bvh_joint, source_side);
    sided.driver = spell(joint.driver, source_side);
    joints.push_back(sided);
  }
}

// A model joint at the same place as its BVH joint, aligned to its bone.
SkeletonMapJoint samePlace(const std::string& model, const std::string& bvh, const std::string& driver = "") {
  return {model, bvh, driver, true, true};
}

// A model joint driven by a BVH joint elsewhere, copying its rotation change.
SkeletonMapJoint drivenBy(const std::string& model, const std::string& bvh) { return {model, bvh, "", false, false}; }

Eigen::Vector3d axisFromName(const std::string& name, const std::string& source, const std::string& key) {
  const std::optional<Eigen::Vector3d> axis = namedAxis(name);
  if (!axis) throw Error(source + ": \"" + key + "\" must be one of +X -X +Y -Y +Z -Z, not \"" + name + "\"");
  return *axis;
}

// The rotation taking the BVH's `up` to +Y and its `forward` to +Z.
Eigen::Matrix3d frameFromAxes(const Eigen::Vector3d& up, const Eigen::Vector3d& forward) {
  Eigen::Matrix3d to_humanfit;
  to_humanfit.row(0) = up.cross(forward).transpose();  // the body's left: +X = Y x Z
  to_humanfit.row(1) = up.transpose();
  to_humanfit.row(2) = forward.transpose();
  return to_humanfit;
}

}  // namespace

SkeletonMap makeHumanDefaultSkeletonMap() {
  SkeletonMap map;
  map.name = "makehuman-default";
  Joints& joints = map.joints;
  // The default rig's `root` bone moves the hips; its head is 7.8 cm behind the pelvis
  // joint, which coincides with spine05's head.
  joints = {samePlace("pelvis", "spine05", "root"), samePlace("spine_01", "spine04"), samePlace("spine_02", "spine03"),
            samePlace("spine_03", "spine02"),       samePlace("neck_01", "neck01"),   samePlace("head", "head")};
  addBothSides(joints, samePlace("clavicle_{side}", "clavicle.{side}"), "L", "R");
  addBothSides(joints, samePlace("upperarm_{side}", "upperarm01.{side}"), "L", "R");
  addBothSides(joints, samePlace("lowerarm_{side}", "lowerarm01.{side}"), "L", "R");
  addBothSides(joints, samePlace("hand_{side}", "wrist.{side}"), "L", "R");
  const char* fingers[] = {"thumb", "index", "middle", "ring", "pinky"};
  for (int finger = 0; finger < 5; ++finger) {
    for (int segment = 1; segment <= 3; ++segment) {
      addBothSides(joints,
                   samePlace(std::string(fingers[finger]) + "_0" + std::to_string(segment) + "_{side}",
                             "finger" + std::to_string(finger + 1) + "-" + std::to_string(segment) + ".{side}"),
                   "L", "R");
    }
  }
  addBothSides(joints, samePlace("thigh_{side}", "upperleg01.{side}"), "L", "R");
  addBothSides(joints, samePlace("calf_{side}", "lowerleg01.{side}"), "L", "R");
  addBothSides(joints, samePlace("foot_{side}", "foot.{side}"), "L", "R");
  // The ball of the foot sits 2.3 cm from the middle toe's base: it follows, unfitted.
  addBothSides(joints, drivenBy("ball_{side}", "toe3-1.{side}"), "L", "R");
  // Blender's frame: Z up, the body faces -Y; decimetres.
  map.to_humanfit = frameFromAxes(Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY());
  map.metres_per_unit = 0.1;
  return map;
}

SkeletonMap cmuSkeletonMap() {
  SkeletonMap map;
  map.name = "cmu";
  Joints& joints = map.joints;
  // CMU's trunk is not MakeHuman's: its Hips and lowerback sit 9 cm above the hip joints
  // (where the model's spine_01 is), Chest2, lowerneck and the collars share one point, the
  // shoulders sit at the base of the neck, and the neck (Neck to Head) rises from shoulder
  // height where the model's (neck_01 to head) starts 9 cm higher and leans forwards. Those
  // joints only drive the trunk's, the neck's and the head's rotations.
  joints = {drivenBy("pelvis", "Hips"), drivenBy("spine_01", "lowerback"), drivenBy("spine_03", "Chest"),
            drivenBy("neck_01", "Neck"), drivenBy("head", "Head")};
  addBothSides(joints, drivenBy("clavicle_{side}", "{side}Collar"), "Left", "Right");
  addBothSides(joints, samePlace("upperarm_{side}", "{side}Shoulder"), "Left", "Right");
  addBothSides(joints, samePlace("lowerarm_{side}", "{side}Elbow"), "Left", "Right");
  addBothSides(joints, samePlace("hand_{side}", "{side}Wrist"), "Left", "Right");
  addBothSides(joints, drivenBy("index_01_{side}", "{side}Fingers"), "L", "R");
  addBothSides(joints, drivenBy("thumb_01_{side}", "{side}Thumb"), "L", "R");
  addBothSides(joints, samePlace("thigh_{side}", "{side}Hip"), "Left", "Right");
  addBothSides(joints, samePlace("calf_{side}", "{side}Knee"), "Left", "Right");
  addBothSides(joints, samePlace("foot_{side}", "{side}Ankle"), "Left", "Right");
  addBothSides(joints, samePlace("ball_{side}", "{side}Toe"), "Left", "Right");
  // The CMU FAQ's factor from the database's unit to metres: (1 / 0.45) * 2.54 / 100.
  map.metres_per_unit = 2.54 / 0.45 / 100.0;
  return map;
}

SkeletonMap sameNamesSkeletonMap(const BodyModel& model) {
  SkeletonMap map;
  map.name = "same-names";
  for (const std::string& name : model.joint_names) map.joints.push_back(samePlace(name, name));
  return map;
}

SkeletonMap builtinSkeletonMap(const BodyModel& model, const BvhMotion& motion, const std::string& source) {
  std::set<std::string> names;
  for (const BvhJoint& joint : motion.joints) names.insert(joint.name);
  for (SkeletonMap map : {sameNamesSkeletonMap(model), makeHumanDefaultSkeletonMap(), cmuSkeletonMap()}) {
    bool all = true;
    for (const SkeletonMapJoint& joint : map.joints) {
      all = all && names.count(joint.bvh_joint) > 0 && (joint.driver.empty() || names.count(joint.driver) > 0);
    }
    if (all) return map;
  }
  throw Error(
      source + ": its skeleton (root joint '" + (motion.joints.empty() ? std::string() : motion.joints[0].name) +
      "') has neither the model's joint names nor those of MakeHuman's default skeleton or CMU's; give a skeleton map file "
      "(--joint-map FILE.json: {\"joints\": {\"<model joint>\": \"<BVH joint>\", ...}, \"up\": \"+Y\", "
      "\"forward\": \"+Z\", \"metres_per_unit\": 0.01})");
}

SkeletonMap parseSkeletonMap(const std::string& text, const std::string& source) {
  const nlohmann::json document = internal::parseJsonDocument(text, source);
  if (!document.is_object()) throw Error(source + ": expected a JSON object with \"joints\"");
  for (const auto& item : document.items()) {
    if (item.key() != "joints" && item.key() != "up" && item.key() != "forward" && item.key() != "metres_per_unit") {
      throw Error(source + ": unknown key \"" + item.key() + "\" (known: joints, up, forward, metres_per_unit)");
    }
  }
  SkeletonMap map;
  map.name = source;
  const auto joints = document.find("joints");
  if (joints == document.end() || !joints->is_object() || joints->empty()) {
    throw Error(source + ": \"joints\" must be a non-empty object mapping model joints to BVH joints");
  }
  std::set<std::string> sources;
  for (const auto& item : joints->items()) {
    SkeletonMapJoint joint;
    joint.model_joint = item.key();
    const std::string where = source + ": joints[\"" + item.key() + "\"]";
    const nlohmann::json& value = item.value();
    if (value.is_string()) {
      joint.bvh_joint = value.get<std::string>();
    } else if (value.is_object()) {
      for (const auto& field : value.items()) {
        const std::string& key = field.key();
        if (key == "joint" || key == "driver") {
          if (!field.value().is_string()) throw Error(where + "." + key + " must be the name of a BVH joint");
          (key == "joint" ? joint.bvh_joint : joint.driver) = field.value().get<std::string>();
        } else if (key == "same_place" || key == "align_to_bone") {
          if (!field.value().is_boolean()) throw Error(where + "." + key + " must be true or false");
          (key == "same_place" ? joint.same_place : joint.align_to_bone) = field.value().get<bool>();
        } else {
          throw Error(where + ": unknown key \"" + key + "\" (known: joint, driver, same_place, align_to_bone)");
        }
      }
    } else {
      throw Error(where + " must be the name of a BVH joint or an object {\"joint\": ...}");
    }
    if (joint.bvh_joint.empty()) throw Error(where + " names no BVH joint");
    if (!sources.insert(joint.bvh_joint).second) {
      throw Error(source + ": BVH joint \"" + joint.bvh_joint + "\" is mapped to more than one model joint");
    }
    map.joints.push_back(joint);
  }
  const auto axis = [&](const char* key, const char* fallback) {
    const auto found = document.find(key);
    if (found != document.end() && !found->is_string())
      throw Error(source + ": \"" + key + "\" must be a string such as \"+Y\"");
    return axisFromName(found == document.end() ? fallback : found->get<std::string>(), source, key);
  };
  const Eigen::Vector3d up = axis("up", "+Y");
  const Eigen::Vector3d forward = axis("forward", "+Z");
  if (std::abs(up.dot(forward)) > 0.5) throw Error(source + ": \"up\" and \"forward\" must be different axes");
  map.to_humanfit = frameFromAxes(up, forward);
  const auto unit = document.find("metres_per_unit");
  if (unit != document.end()) {
    if (!unit->is_number() || !(unit->get<double>() > 0) || !std::isfinite(unit->get<double>())) {
      throw Error(source + ": \"metres_per_unit\" must be a positive number");
    }
    map.metres_per_unit = unit->get<double>();
  }
  return map;
}

SkeletonMap readSkeletonMap(const std::string& path) {
  std::ifstream stream(path);
  if (!stream) throw Error(path + ": cannot open the skeleton map file");
  std::ostringstream text;
  text << stream.rdbuf();
  return parseSkeletonMap(text.str(), path);
}

SkeletonMap skeletonMapFor(const BodyModel& model, const BvhMotion& motion, const std::string& source,
                           const std::string& map_path) {
  return map_path.empty() ? builtinSkeletonMap(model, motion, source) : readSkeletonMap(map_path);
}

}  // namespace humanfit
