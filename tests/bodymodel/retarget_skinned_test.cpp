// Retargeting CMU motion onto the default model, checked vertex by vertex against the
// source-skinned mesh: the same frames retargeted onto the CMU rig's own body model
// (buildMakeHumanRigModel(assets, "cmu_mb"): the MakeHuman base mesh skinned by the
// MotionBuilder skeleton that CMU's names correspond to, with its own skinning weights).
//
// What the figures are made of (every 100th frame of the three takes):
//  - the shapes alone: 24.6 mm mean at rest (base mesh against the default model with the
//    betas fitted to CMU's bone lengths);
//  - the necks and heads: cmu_mb's Neck1 -> Head bone leans 21 degrees back at rest,
//    game_engine's neck_01 -> head 19.5 degrees forward; both copy CMU's neck and head
//    rotations, so the heads stay that far apart;
//  - the trunks: from the hip joints to the shoulders the bodies are 6 (default) and 8 cm
//    (cmu_mb, no shape space) longer than CMU's skeleton, whose shoulders sit at the neck's
//    base; both hold their trunk near CMU's rotations, so the arms land differently.
// By part: fingers 36 mm, head and neck 27, arms 25, hands 24, legs 23, feet 21, torso 20.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../../bodymodel/src/makehuman_assets.h"
#include "../../bodymodel/src/makehuman_skeleton.h"
#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/bvh.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/retarget.h"
#include "humanfit/core/statistics.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

const std::string kAssets = HUMANFIT_TEST_ASSETS;
const std::string kCmu = kAssets + "/../mocap/cmu";

bool haveAssets() {
  return std::filesystem::exists(kAssets + "/3dobjs/base.obj") &&
         std::filesystem::exists(kAssets + "/rigs/standard/rig.cmu_mb.json") &&
         std::filesystem::exists(HUMANFIT_TEST_DEFAULT_MODEL);
}

// The default model and the cmu_mb rig model, built once for the whole file.
const BodyModel& defaultModel() {
  static const std::unique_ptr<BodyModel> model =
      std::make_unique<BodyModel>(loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL));
  return *model;
}
const BodyModel& cmuRigModel() {
  static const std::unique_ptr<BodyModel> model =
      std::make_unique<BodyModel>(buildMakeHumanRigModel(kAssets, "cmu_mb"));
  return *model;
}

Points restJoints(const BodyModel& model) { return model.joint_regressor * model.template_vertices; }

// Each bone head of rig `rig_name` on the base mesh: the mean of its head vertices.
std::map<std::string, Eigen::RowVector3d> rigHeads(const std::string& rig_name) {
  const makehuman::BaseMesh base = makehuman::readBaseMesh(kAssets + "/3dobjs/base.obj");
  const makehuman::VertexGroups groups =
      makehuman::readVertexGroups(kAssets + "/mesh_metadata/basemesh_vertex_groups.json");
  std::map<std::string, Eigen::RowVector3d> heads;
  for (const makehuman::RigBone& bone : makehuman::readRig(kAssets + "/rigs/standard/rig." + rig_name + ".json", groups,
                                                           static_cast<int>(base.vertices.rows()))) {
    Eigen::RowVector3d head = Eigen::RowVector3d::Zero();
    for (const int vertex : bone.head_vertices) head += base.vertices.row(vertex);
    heads[bone.name] = head / static_cast<double>(bone.head_vertices.size());
  }
  return heads;
}

// Per-vertex distances between two meshes of the same vertex order after removing their mean offset.
Eigen::VectorXd centredDistances(const Points& a, const Points& b) {
  const Points difference = a - b;
  const Eigen::RowVector3d mean = difference.colwise().mean();
  return (difference.rowwise() - mean).rowwise().norm();
}

double mean(const std::vector<double>& values) {
  double sum = 0;
  for (const double value : values) sum += value;
  return sum / static_cast<double>(values.size());
}

// The cmu_mb rig's map from CMU's names (mocap/README.md), with the roles cmuSkeletonMap()
// gives the default model's joints: the trunk, the neck, the head, the collars and the hand
// segments only drive rotations; the limbs are the same place, aligned to their bone. LHipJoint and RHipJoint, which
// the default model lacks, are driven by CMU's (whose channels are zero in these takes: they turn with the hips).
SkeletonMap cmuRigMap() {
  SkeletonMap map;
  const SkeletonMap reference = cmuSkeletonMap();
  map.name = "cmu-to-cmu_mb";
  map.to_humanfit = reference.to_humanfit;
  map.metres_per_unit = reference.metres_per_unit;
  const auto driven = [&](const std::string& model, const std::string& bvh) {
    map.joints.push_back({model, bvh, "", false, false});
  };
  const auto same = [&](const std::string& model, const std::string& bvh) {
    map.joints.push_back({model, bvh, "", true, true});
  };
  driven("Hips", "Hips");
  driven("LowerBack", "lowerback");
  driven("Spine", "Chest");
  driven("Spine1", "Chest2");
  driven("Neck", "lowerneck");
  driven("Neck1", "Neck");
  driven("Head", "Head");
  for (const std::string side : {"Left", "Right"}) {
    const std::string s = side.substr(0, 1);  // L, R
    driven(s + "HipJoint", s + "HipJoint");
    same(side + "UpLeg", side + "Hip");
    same(side + "Leg", side + "Knee");
    same(side + "Foot", side + "Ankle");
    same(side + "ToeBase", side + "Toe");
    driven(side + "Shoulder", side + "Collar");
    same(side + "Arm", side + "Shoulder");
    same(side + "ForeArm", side + "Elbow");
    same(side + "Hand", side + "Wrist");
    driven(side + "FingerBase", (s == "L" ? "lhand" : "rhand"));
    driven(side + "HandFinger1", s + "Fingers");
    driven(s + "Thumb", s + "Thumb");
  }
  return map;
}

// The body part of each vertex: that of the joint with its largest skinning weight in
// `model` (the default model's names): "fingers" (thumb_*, index_*, middle_*, ring_*,
// pinky_*), "hands", "arms", "torso" (pelvis, spine, clavicles), "head and neck", "legs", "feet".
std::vector<std::string> bodyParts(const BodyModel& model) {
  const auto part = [](const std::string& joint) -> std::string {
    const auto starts = [&](const char* prefix) { return joint.rfind(prefix, 0) == 0; };
    if (starts("thumb_") || starts("index_") || starts("middle_") || starts("ring_") || starts("pinky_"))
      return "fingers";
    if (starts("hand_")) return "hands";
    if (starts("upperarm_") || starts("lowerarm_")) return "arms";
    if (starts("pelvis") || starts("spine_") || starts("clavicle_")) return "torso";
    if (starts("neck_") || joint == "head") return "head and neck";
    if (starts("thigh_") || starts("calf_")) return "legs";
    return "feet";
  };
  std::vector<std::string> parts(model.numVertices());
  for (int vertex = 0; vertex < model.numVertices(); ++vertex) {
    int best = -1;
    double best_weight = -1;
    for (SparseMatrixRowMajor::InnerIterator it(model.skinning_weights, vertex); it; ++it) {
      if (it.value() > best_weight) {
        best_weight = it.value();
        best = static_cast<int>(it.col());
      }
    }
    parts[vertex] = part(model.joint_names[best]);
  }
  return parts;
}

TEST(MakeHumanRigModel, CmuRigKeepsEveryBoneOnTheDefaultModelsMesh) {
  if (!haveAssets()) GTEST_SKIP() << "no MakeHuman assets or default model at " << kAssets;
  const BodyModel& rig = cmuRigModel();
  const BodyModel& body = defaultModel();
  EXPECT_NO_THROW(validateBodyModel(rig, "cmu_mb rig model"));
  const nlohmann::json rig_file = makehuman::readJsonFile(kAssets + "/rigs/standard/rig.cmu_mb.json");
  ASSERT_EQ(rig.numJoints(), static_cast<int>(rig_file.size()));
  EXPECT_EQ(rig.numJoints(), 31);
  EXPECT_EQ(rig.joint_names[0], "Hips");
  EXPECT_EQ(rig.parents[rig.jointIndex("LowerBack")], 0);
  EXPECT_EQ(rig.parents[rig.jointIndex("LHipJoint")], 0);
  EXPECT_EQ(rig.parents[rig.jointIndex("RHipJoint")], 0);
  for (int k = 1; k < rig.numJoints(); ++k) {
    EXPECT_EQ(rig.joint_names[rig.parents[k]], rig_file[rig.joint_names[k]]["parent"].get<std::string>());
  }
  EXPECT_EQ(rig.numShapeComponents(), 0);
  EXPECT_FALSE(rig.hasPoseBlendShapes());
  ASSERT_EQ(rig.numVertices(), body.numVertices());
  EXPECT_TRUE(rig.faces == body.faces);

  // The base mesh against the default model's template (its population's mean body).
  const Eigen::VectorXd offsets = (rig.template_vertices - body.template_vertices).rowwise().norm();
  const double mean_offset = offsets.mean();
  const double p95_offset = quantile(std::vector<double>(offsets.data(), offsets.data() + offsets.size()), 0.95);
  std::printf("base mesh vs default template: mean %.1f mm, p95 %.1f mm, max %.1f mm\n", 1000 * mean_offset,
              1000 * p95_offset, 1000 * offsets.maxCoeff());
  // Measured 26.9 mm mean, 50.3 mm p95, 58.8 mm max (the base mesh is 4.8 cm narrower
  // across the hands, 0.6 cm taller).
  EXPECT_LT(mean_offset, 0.029);
  EXPECT_LT(p95_offset, 0.054);
  EXPECT_LT(offsets.maxCoeff(), 0.063);

  // The rest joints are the rig's bone heads on the base mesh (joint cube or vertex means).
  const Points joints = restJoints(rig);
  for (const auto& [name, head] : rigHeads("cmu_mb")) {
    EXPECT_LT((joints.row(rig.jointIndex(name)) - head).norm(), 1e-4) << name;
  }

  // Every skin vertex has a weight of its own in weights.cmu_mb.json (nothing is filled in).
  const int num_mesh_vertices = static_cast<int>(makehuman::readBaseMesh(kAssets + "/3dobjs/base.obj").vertices.rows());
  const makehuman::BoneWeights weights =
      makehuman::readSkinningWeights(kAssets + "/rigs/standard/weights.cmu_mb.json", num_mesh_vertices);
  std::vector<double> sums(rig.numVertices(), 0.0);
  for (const auto& [bone, entries] : weights) {
    for (const auto& [vertex, weight] : entries) {
      if (vertex < rig.numVertices()) sums[vertex] += weight;
    }
  }
  EXPECT_GT(*std::min_element(sums.begin(), sums.end()), 0.999);
}

TEST(MakeHumanRigModel, GameEngineRigHasTheDefaultModelsJointsAndWeights) {
  if (!haveAssets()) GTEST_SKIP() << "no MakeHuman assets or default model at " << kAssets;
  const BodyModel rig = buildMakeHumanRigModel(kAssets, "game_engine");
  const BodyModel& body = defaultModel();
  ASSERT_EQ(rig.numJoints(), body.numJoints() + 1);
  EXPECT_EQ(rig.joint_names[0], "Root");
  EXPECT_EQ(rig.joint_names[1], "pelvis");
  const Points rig_joints = restJoints(rig);
  const Points body_joints = restJoints(body);
  // The heads, but Root's: on the floor between the feet, outside the skin, it is the
  // nearest point the skin's vertices reach.
  for (const auto& [name, head] : rigHeads("game_engine")) {
    EXPECT_LT((rig_joints.row(rig.jointIndex(name)) - head).norm(), name == "Root" ? 0.004 : 1e-4) << name;
  }
  double total = 0;
  double worst = 0;
  std::string worst_joint;
  for (int k = 0; k < body.numJoints(); ++k) {
    const int r = rig.jointIndex(body.joint_names[k]);
    EXPECT_EQ(rig.parents[r], body.parents[k] + 1) << body.joint_names[k];
    const double distance = (rig_joints.row(r) - body_joints.row(k)).norm();
    total += distance;
    if (distance > worst) {
      worst = distance;
      worst_joint = body.joint_names[k];
    }
  }
  std::printf(
      "game_engine rig joints on the base mesh vs the default model's at zero shape: mean %.1f mm, "
      "max %.1f mm (%s)\n",
      1000 * total / body.numJoints(), 1000 * worst, worst_joint.c_str());
  // Measured 41.0 mm mean, 51.1 mm max (middle_03_r): the base mesh is not the population's
  // mean body (their joints differ by (0.1, 22.7, -14.5) mm on average, the fingers by 5 cm).
  EXPECT_LT(total / body.numJoints(), 0.044);
  EXPECT_LT(worst, 0.055);

  // The same weights as the default model's, Root's (none on the skin) aside.
  double weight_difference = 0;
  for (int vertex = 0; vertex < body.numVertices(); ++vertex) {
    for (int k = 0; k < body.numJoints(); ++k) {
      const double expected = body.skinning_weights.coeff(vertex, k);
      double actual = rig.skinning_weights.coeff(vertex, rig.jointIndex(body.joint_names[k]));
      if (k == 0) actual += rig.skinning_weights.coeff(vertex, 0);
      weight_difference = std::max(weight_difference, std::abs(actual - expected));
    }
  }
  EXPECT_LT(weight_difference, 1e-6);
}

TEST(MakeHumanRigModel, ErrorsNameTheFileAtFault) {
  using makehuman::RigBone;
  using ::testing::HasSubstr;
  if (std::filesystem::exists(kAssets + "/3dobjs/base.obj")) {
    EXPECT_THAT(testing::errorMessage([] { buildMakeHumanRigModel(kAssets, "no_such_rig"); }),
                HasSubstr("rigs/standard/rig.no_such_rig.json' does not exist"));
  }
  // The whole-rig skeleton, on a made-up rig of three bones and two vertices.
  const std::vector<RigBone> bones = {
      {"a", "", {0}, "MEAN", {}}, {"b", "a", {1}, "MEAN", {}}, {"c", "a", {1}, "MEAN", {}}};
  const makehuman::BoneWeights weights = {{"a", {{0, 1.0}}}, {"b", {{1, 0.5}}}, {"c", {{1, 0.5}}}};
  const makehuman::Skeleton skeleton = makehuman::buildRigSkeleton(bones, weights, 2, "rig.json", "weights.json");
  EXPECT_EQ(skeleton.joint_names, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(skeleton.parents, (std::vector<int>{-1, 0, 0}));
  EXPECT_NEAR(skeleton.skinning_weights.coeff(1, 2), 0.5, 1e-12);
  std::vector<RigBone> two_roots = bones;
  two_roots[2].parent.clear();
  EXPECT_THAT(
      testing::errorMessage([&] { makehuman::buildRigSkeleton(two_roots, weights, 2, "rig.json", "weights.json"); }),
      HasSubstr("'rig.json': the rig must have one root bone, it has 2"));
  std::vector<RigBone> orphan = bones;
  orphan[2].parent = "z";
  EXPECT_THAT(
      testing::errorMessage([&] { makehuman::buildRigSkeleton(orphan, weights, 2, "rig.json", "weights.json"); }),
      HasSubstr("'rig.json': rig bone 'c' has the unknown parent 'z'"));
  std::vector<RigBone> cycle = bones;
  cycle[1].parent = "c";
  cycle[2].parent = "b";
  EXPECT_THAT(
      testing::errorMessage([&] { makehuman::buildRigSkeleton(cycle, weights, 2, "rig.json", "weights.json"); }),
      HasSubstr("'rig.json': 2 rig bones do not descend from the root bone 'a'"));
  EXPECT_THAT(testing::errorMessage([&] {
                makehuman::buildRigSkeleton(bones, {{"a", {{0, 1.0}}}}, 2, "rig.json", "weights.json");
              }),
              HasSubstr("'weights.json': body vertex 1 has no skinning weight"));
}

TEST(RetargetSkinned, CmuTakesOnTheDefaultModelAgainstTheCmuRigsOwnSkinning) {
  if (!haveAssets() || !std::filesystem::exists(kCmu + "/131_01.bvh")) {
    GTEST_SKIP() << "no MakeHuman assets, default model or CMU takes at " << kCmu;
  }
  const BodyModel& body = defaultModel();
  const BodyModel& rig = cmuRigModel();
  const std::vector<std::string> parts = bodyParts(body);
  const long num_fingers = std::count(parts.begin(), parts.end(), "fingers");
  std::printf("finger vertices (largest default-model weight on a finger joint): %ld of %d\n", num_fingers,
              body.numVertices());
  RetargetOptions rig_options;
  rig_options.fit_shape = false;  // the rig model has no shape space

  std::vector<double> all_errors;
  std::vector<double> all_body_errors;                        // without the fingers
  std::map<std::string, std::pair<double, int>> part_errors;  // sum, count
  double worst_rig_joint = 0;
  double worst_frame_mean = 0;
  double worst_frame_p95 = 0;
  double worst_frame_body_mean = 0;
  double worst_frame_body_p95 = 0;
  for (const char* take : {"131_01", "131_02", "131_03"}) {
    const BvhMotion motion = readBvh(kCmu + "/" + take + ".bvh");
    const BvhRetargeter onto_rig(rig, motion, cmuRigMap(), rig_options);
    const BvhRetargeter onto_body(body, motion, cmuSkeletonMap());
    const std::vector<std::string> compared = onto_rig.comparedJoints();
    std::vector<int> compared_sources;
    for (const std::string& name : compared) {
      for (const SkeletonMapJoint& pair : onto_rig.map().joints) {
        if (pair.model_joint == name) compared_sources.push_back(motion.jointIndex(pair.bvh_joint));
      }
    }
    ASSERT_EQ(compared_sources.size(), compared.size());
    // The floor: the shapes alone, both bodies at rest (the default model with the betas
    // the retargeting fitted to CMU's bone lengths).
    BodyParameters shaped = BodyParameters::restPose(body);
    shaped.shape = onto_body.shape();
    const Eigen::VectorXd rest = centredDistances(rig.template_vertices, posedMesh(body, shaped).vertices);
    std::printf("%s at rest (shapes only): vertices mean %.1f p95 %.1f mm\n", take, 1000 * rest.mean(),
                1000 * quantile(std::vector<double>(rest.data(), rest.data() + rest.size()), 0.95));
    EXPECT_LT(rest.mean(), 0.028) << take;  // measured 24.6 mm for every take (one subject)
    std::vector<double> take_errors;
    std::vector<double> take_body_errors;
    for (int frame = 0; frame < motion.numFrames(); frame += 100) {
      const RetargetedFrame rig_frame = onto_rig.retarget(frame);
      const RetargetedFrame body_frame = onto_body.retarget(frame);

      // The rig's same-place joints reach the BVH's; check the reported distances too.
      const BodyState<double> rig_state = evaluateBody(rig, rig_frame.parameters);
      const Points source = onto_rig.sourceJointPositions(frame);
      ASSERT_EQ(rig_frame.joint_errors.size(), static_cast<Eigen::Index>(compared.size()));
      for (std::size_t i = 0; i < compared.size(); ++i) {
        const double distance =
            (rig_state.posed_joints.row(rig.jointIndex(compared[i])) - source.row(compared_sources[i])).norm();
        EXPECT_NEAR(distance, rig_frame.joint_errors[i], 1e-6) << take << " frame " << frame << " " << compared[i];
      }
      worst_rig_joint = std::max(worst_rig_joint, rig_frame.maxJointError());
      // Measured 18.3 to 21.7 mm per frame, the worst joint 44.1 to 49.9 mm (the rig has no
      // shape space: its trunk is 8 cm longer than CMU's).
      EXPECT_LT(rig_frame.meanJointError(), 0.024) << take << " frame " << frame;
      EXPECT_LT(rig_frame.maxJointError(), 0.053) << take << " frame " << frame;

      const Eigen::VectorXd distances =
          centredDistances(rig_state.vertices, posedMesh(body, body_frame.parameters).vertices);
      std::vector<double> errors(distances.data(), distances.data() + distances.size());
      std::vector<double> body_errors;
      for (int v = 0; v < body.numVertices(); ++v) {
        if (parts[v] != "fingers") body_errors.push_back(errors[v]);
        part_errors[parts[v]].first += errors[v];
        ++part_errors[parts[v]].second;
      }
      const double frame_mean = mean(errors);
      const double frame_p95 = quantile(errors, 0.95);
      const double frame_body_mean = mean(body_errors);
      const double frame_body_p95 = quantile(body_errors, 0.95);
      std::printf(
          "%s frame %4d: vertices mean %5.1f p95 %5.1f mm; without fingers mean %5.1f p95 %5.1f mm; "
          "rig joints to BVH mean %4.1f max %4.1f mm; default model joints mean %4.1f max %4.1f mm\n",
          take, frame, 1000 * frame_mean, 1000 * frame_p95, 1000 * frame_body_mean, 1000 * frame_body_p95,
          1000 * rig_frame.meanJointError(), 1000 * rig_frame.maxJointError(), 1000 * body_frame.meanJointError(),
          1000 * body_frame.maxJointError());
      // Measured at worst 34.3 mm mean, 76.9 mm p95; without the fingers 31.9 and 48.1 mm.
      EXPECT_LT(frame_mean, 0.037) << take << " frame " << frame;
      EXPECT_LT(frame_p95, 0.081) << take << " frame " << frame;
      EXPECT_LT(frame_body_mean, 0.035) << take << " frame " << frame;
      EXPECT_LT(frame_body_p95, 0.052) << take << " frame " << frame;
      worst_frame_mean = std::max(worst_frame_mean, frame_mean);
      worst_frame_p95 = std::max(worst_frame_p95, frame_p95);
      worst_frame_body_mean = std::max(worst_frame_body_mean, frame_body_mean);
      worst_frame_body_p95 = std::max(worst_frame_body_p95, frame_body_p95);
      take_errors.insert(take_errors.end(), errors.begin(), errors.end());
      take_body_errors.insert(take_body_errors.end(), body_errors.begin(), body_errors.end());
    }
    std::printf("%s: vertices mean %.1f p95 %.1f mm; without fingers mean %.1f p95 %.1f mm\n", take,
                1000 * mean(take_errors), 1000 * quantile(take_errors, 0.95), 1000 * mean(take_body_errors),
                1000 * quantile(take_body_errors, 0.95));
    all_errors.insert(all_errors.end(), take_errors.begin(), take_errors.end());
    all_body_errors.insert(all_body_errors.end(), take_body_errors.begin(), take_body_errors.end());
  }
  const double overall_mean = mean(all_errors);
  const double overall_p95 = quantile(all_errors, 0.95);
  const double overall_body_mean = mean(all_body_errors);
  const double overall_body_p95 = quantile(all_body_errors, 0.95);
  std::printf(
      "all takes: vertices mean %.1f p95 %.1f mm; without fingers mean %.1f p95 %.1f mm; worst frame: "
      "mean %.1f p95 %.1f mm, without fingers mean %.1f p95 %.1f mm; rig joints to BVH max %.1f mm\n",
      1000 * overall_mean, 1000 * overall_p95, 1000 * overall_body_mean, 1000 * overall_body_p95,
      1000 * worst_frame_mean, 1000 * worst_frame_p95, 1000 * worst_frame_body_mean, 1000 * worst_frame_body_p95,
      1000 * worst_rig_joint);
  std::printf("mean by body part (mm):");
  for (const auto& [part, sum] : part_errors) std::printf(" %s %.1f;", part.c_str(), 1000 * sum.first / sum.second);
  std::printf("\n");
  RecordProperty("vertex_error_mean_mm", std::to_string(1000 * overall_mean));
  RecordProperty("vertex_error_p95_mm", std::to_string(1000 * overall_p95));
  RecordProperty("vertex_error_without_fingers_mean_mm", std::to_string(1000 * overall_body_mean));
  RecordProperty("vertex_error_without_fingers_p95_mm", std::to_string(1000 * overall_body_p95));
  // Measured 26.5 mm mean, 48.6 mm p95; without the fingers 24.0 and 42.2 mm.
  EXPECT_LT(overall_mean, 0.029);
  EXPECT_LT(overall_p95, 0.052);
  EXPECT_LT(overall_body_mean, 0.027);
  EXPECT_LT(overall_body_p95, 0.046);
}

}  // namespace
}  // namespace humanfit
