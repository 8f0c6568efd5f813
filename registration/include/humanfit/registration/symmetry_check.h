#pragma once
// Detects and fixes left/right swaps and front/back flips in a template-to-scan map.
//
// Intrinsic descriptors (WKS, landmark kernel maps) cannot tell a body from its mirror
// image: the left/right reflection is an isometry, so a functional map may send the left
// arm to the right one, or the whole body to its mirror. A mirror image reverses
// orientation, which outward normals reveal. For a template vertex v with outward normal
// n, take two template vertices a, b about `triple_radius` away along tangent directions
// t1, t2 (t1 x t2 = n), so (v, a, b) turns counter-clockwise seen from outside. A correct
// map keeps that turn on the scan:  ((p_a - p_v) x (p_b - p_v)) . n_scan(p_v) > 0;  a
// mirrored region reverses it. The orientation score of a region is the fraction of its
// triples that keep their turn (about 1 for a correct map, about 0 for a mirrored one, 0.5
// for noise). The triples span centimetres, so the map's vertex-scale jitter does not
// matter; a front/back flip of a region alone is a reflection too and scores low.
//
// Regions of the rest template: centre (|x| < 3 cm), and upper/lower (above/below the root
// joint) left (+x) / right (-x). Fixes, in order:
//   1. centre score < 0.5: the midline maps onto itself under the reflection, so a
//      mirrored midline means a mirrored body (swapped limbs leave it intact); the map is
//      composed with the template's mirror map (pi'(v) = pi(mirror(v))), which turns a
//      mirrored map into a correct one;
//   2. a mirror pair of regions (upper-left and upper-right, lower-left and lower-right)
//      both below `reliable_score`: the pair is swapped the same way, and kept if both
//      then score at least reliable_score;
//   3. any region still below reliable_score: its vertices are marked unreliable (-1), so
//      the model fit does not use them.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

// Orientation triples on a rest template, computed once per model.
struct OrientationTriples {
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> triples;  // (v, a, b) per row
  Eigen::VectorXi regions;                                         // region of each triple (index into regionNames())
  Eigen::VectorXi vertex_regions;                                  // #V region of each template vertex
  std::vector<int> mirror;  // #V mirror vertex (the model's, or nearest to the reflected position)
};

// "centre", "upper left", "upper right", "lower left", "lower right".
const std::vector<std::string>& regionNames();

// Inputs:
//   model          the body model (template, faces, skinning not used; mirror when present)
//   triple_radius  distance of a triple's corners from its centre, metres
//   max_triples    triples kept (an evenly strided subset of the template vertices)
// Throws humanfit::Error on a template without faces.
OrientationTriples orientationTriples(const BodyModel& model, double triple_radius = 0.03, int max_triples = 3000);

struct RegionOrientation {
  std::string name;
  int triples = 0;          // triples scored (their three corners mapped)
  double score_before = 0;  // fraction keeping their turn, before the fixes
  double score_after = 0;   // and after
  std::string action;       // "kept", "swapped with its mirror", "unreliable"
};

struct SymmetryReport {
  double whole_body_before = 0;  // orientation score of the whole map before the fixes
  double whole_body_after = 0;
  bool mirrored_whole_body = false;
  std::vector<RegionOrientation> regions;
  std::vector<std::string> fixes;  // human-readable, empty when nothing was changed
  std::string oneLine() const;
};

// Orientation score of a map over all triples (or one region when region >= 0).
// Returns 0.5 when no triple can be scored.
double orientationScore(const OrientationTriples& triples, const Eigen::VectorXi& template_to_scan,
                        const Points& scan_vertices, const Points& scan_normals, int region = -1,
                        int* scored = nullptr);

// Checks template_to_scan (#V template vertex -> scan vertex) and fixes it in place (see
// the header comment). scan_normals must point out of the body.
// Throws humanfit::Error on mismatched sizes or map entries out of range.
SymmetryReport checkAndFixSymmetry(const OrientationTriples& triples, const Points& scan_vertices,
                                   const Points& scan_normals, Eigen::VectorXi& template_to_scan,
                                   double reliable_score = 0.6);

}  // namespace humanfit
