#pragma once
// A pose-diverse corpus of simulated scans for tests and benchmarks
// (bench/bench_registration_poses.cpp): people kneeling, squatting, sitting, lying down,
// reaching, jumping, ... rather than the modest random angles about the A-pose of
// randomPlausibleBody (random_body.h).
//
// wideRandomPoses draws `per_family` poses of each of eleven families. A family is a base
// pose written with the joint names of the default model (game_engine rig: pelvis,
// spine_01..03, neck_01, head, clavicle_l/r, upperarm_l/r, lowerarm_l/r, hand_l/r,
// thigh_l/r, calf_l/r, foot_l/r, ball_l/r and the fingers) plus random variation per joint
// (uniform ranges, some Gaussian jitter), then clamped into defaultJointLimits(model) in each
// joint's limit frame (as randomPlausibleBody clamps: p <- F clamp(F^T p, lower, upper)).
// Joints a family does not mention (fingers, toes, often the neck and hands) get the small
// random angles of randomPlausibleBody (N(0, (0.5 sigma)^2), sigma the pose prior's). The
// families and their base poses (pose_corpus_families.cpp; angles are the random ranges):
//   arms_overhead   both upper arms raised sideways to 68-92 degrees above horizontal,
//                   elbows nearly straight, shoulders shrugged, the back a little arched
//   deep_squat      heels down: pelvis tilted forwards, thighs 5-22 degrees above
//                   horizontal and spread, knees bent 126-140 degrees, feet flat, trunk
//                   leaning forwards, head up, arms forwards for balance
//   sitting         (on an unscanned chair) thighs horizontal (9 degrees either way
//                   about X), knees bent so the shins are within 20 degrees of vertical,
//                   feet flat, trunk upright to slouched, forearms forwards over the lap
//   kneeling        both knees on the floor: thighs from upright to 35 degrees forwards
//                   (hips back towards the heels), shins lying behind; toes tucked under (the foot upright on
//                   them) or the instep down as far as the ankle allows; arms down
//   crouching       on the balls of the feet (heels raised, toes flat): thighs 5-30
//                   degrees above horizontal, knees bent 132-143 degrees, trunk bent well
//                   forwards, arms hanging down in front
//   twisting        trunk twisted about its vertical axis (0.2-0.4 rad per spine joint,
//                   one direction, the neck further), the arms swinging with it, feet
//                   apart, one leg a little forwards
//   one_leg_raised  standing on one straight leg, the other lifted forwards (knee from
//                   straight to bent), sideways, or behind with the knee bent (cycled by
//                   index), arms out for balance
//   lying_down      the whole body (root) rotated onto the back, the front, the left or
//                   the right side (cycled by index), tilted up to 10 degrees more; arms
//                   from along the sides to above the head, one knee bent (on the side:
//                   the upper leg drawn forwards), limbs never pushed into the floor
//   reaching        one arm stretched 15-80 degrees above horizontal, from sideways to
//                   forwards, elbow straight, shoulder raised, trunk leaning with it,
//                   often on tiptoe; the other arm anywhere from hanging to half raised
//   t_pose          arms straight out sideways within about 8 degrees of horizontal,
//                   legs straight and a little apart
//   jumping         in the air: thighs lifted 60-110 degrees, knees bent 75-130
//                   degrees, feet pointed, arms raised 45-90 degrees
// Pose values are SMPL-style (bodymodel/forward.h): one axis-angle 3-vector per joint relative to the
// parent in world-aligned rest frames. A pose's root entries hold the whole-body
// orientation other than heading (e.g. lying on the back); corpusCases adds a heading
// about +Y on the left: root = R_y(heading) R_root.
//
// Deterministic for a seed on one platform (std::mt19937_64 and libstdc++'s
// distributions; and one compiler, since the draws for one call's arguments follow its
// argument evaluation order). The family geometry is checked by tests/fitting/pose_corpus_test.cpp
// on the default model; other models need the joint names above (wideRandomPoses throws
// humanfit::Error naming a missing joint).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/fitting/virtual_scanner.h"

namespace humanfit {

// One pose of the corpus: a name ("kneeling-3", or later "bvh/sit01", "cmu/131_03@f480"),
// its family ("kneeling", ..., "mocap" for poses that other code supplies) and 3#J pose
// values (root entries: the whole-body orientation other than heading, e.g. lying down;
// heading is added per case).
struct CorpusPose {
  std::string name;
  std::string family;
  Eigen::VectorXd pose;
};

// The eleven family names in the order wideRandomPoses emits them.
const std::vector<std::string>& corpusPoseFamilies();

// Random wide poses within defaultJointLimits(model): `per_family` of each family (family
// by family, in corpusPoseFamilies() order; names "<family>-<i>", i from 0), from `seed`.
// Throws humanfit::Error for per_family < 0 or a model without the default joint names.
std::vector<CorpusPose> wideRandomPoses(const BodyModel& model, int per_family, uint64_t seed);

// Poses of motion capture, retargeted onto `model` (bodymodel/retarget.h, built-in maps):
// every .bvh file of `makehuman_poses` (MakeHuman's 15 single-frame poses; family
// "makehuman", names "bvh/<file stem>") and `frames_per_take` frames of every .bvh file of
// `cmu_takes` (family "cmu", names "cmu/<stem>@f<frame>"; one frame drawn uniformly from
// each of frames_per_take equal parts of the take, from `seed`). Files are taken in name
// order. The root keeps the capture's tilt but not its heading (the rotation about +Y that
// turns the body's forward axis is removed; corpusCases adds its own). A folder that does
// not exist gives no poses; a file that cannot be read or retargeted throws its Error.
std::vector<CorpusPose> capturedPoses(const BodyModel& model, const std::string& makehuman_poses,
                                      const std::string& cmu_takes, int frames_per_take, uint64_t seed);

enum class CorpusScanKind { Remesh, Cloud, Depth };
std::string corpusScanKindName(CorpusScanKind kind);  // "remesh", "cloud", "depth"

struct CorpusOptions {
  uint64_t seed = 1;
  int scan_points = 20000;  // remesh vertices / cloud points / about this many depth points
  double noise_mm = 2.0;
  // Cycled over the cases: case i is scanned as kinds[i % kinds.size()].
  std::vector<CorpusScanKind> kinds = {CorpusScanKind::Remesh, CorpusScanKind::Cloud, CorpusScanKind::Depth};
  // Shape: betas ~ N(0, 1) (the first 10, clipped to +-2.5); heading uniform in [0, 2 pi)
  // about +Y.
};

// Checks kinds not empty, scan_points >= 100 and noise_mm finite and >= 0; throws
// humanfit::Error naming the field. corpusCases calls it.
void validateCorpusOptions(const CorpusOptions& options);

struct CorpusCase {
  std::string name;
  std::string family;
  BodyParameters truth;  // shape, pose (heading included), zero translation, scale 1
  CorpusScanKind kind;
  uint64_t scan_seed;  // the virtual scanner's seed
};

// One case per pose, deterministic for options.seed: random shape and heading, scan kind
// cycled. Throws humanfit::Error on a pose of the wrong size, empty kinds,
// scan_points < 100 or a negative or non-finite noise_mm.
std::vector<CorpusCase> corpusCases(const BodyModel& model, const std::vector<CorpusPose>& poses,
                                    const CorpusOptions& options);

// The case scanned by the virtual scanner with options.noise_mm of noise and the case's
// scan seed: remesh -> ScanMode::RemeshedSurface with scan_points vertices, cloud ->
// SurfaceSamples with scan_points points, depth -> DepthViews (4 views, 4 holes). Depth
// cameras stay where a scanning rig built for the standing person would put them: at 0.72
// of the body's standing height (same shape, pose zero; or of the posed height if that is
// taller, e.g. arms overhead) above the posed body's lowest point, so they look down on a
// lying or crouching body, 2.5 m from it, moved back in 10% steps until every vertex of
// the posed body lies inside every view's image (with 2% to spare). The image size starts
// from bench/bench_registration.cpp's rule (640x480 scaled by sqrt(scan_points / 4 /
// 38400)), which gives only about a third of scan_points on the default body, and is then
// rescaled once by sqrt(scan_points / points of a trial scan), so that the scan has about
// scan_points points (within a few percent).
VirtualScan scanCorpusCase(const BodyModel& model, const CorpusCase& c, const CorpusOptions& options);

// The virtual scanner options scanCorpusCase uses for that case (the depth camera
// placement needs the posed body).
VirtualScanOptions corpusScanOptions(const BodyModel& model, const CorpusCase& c, const CorpusOptions& options);

// Vertices whose largest skinning weight belongs to a finger or thumb joint (names starting
// thumb_, index_, middle_, ring_, pinky_): excluded in the "without fingers" figures.
std::vector<bool> fingerVertices(const BodyModel& model);
// The finger vertices and those skinned mostly to a hand joint (names starting hand_): a
// quarter of the default model's vertices (3192 of 13380).
std::vector<bool> handVertices(const BodyModel& model);

}  // namespace humanfit
