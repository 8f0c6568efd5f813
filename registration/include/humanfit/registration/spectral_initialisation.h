#pragma once
// Step 3 of the registration pipeline (FARM, Marin et al. 2020, sec. 4): a dense map from
// the model template to the scan, found in the spectral domain.
//
// The template and the scan's working shape each get their first k eigenpairs
// (SpectralShape caches them; the template's are reused across scans). Descriptors are
// the WKS plus one wave-kernel map per extremity landmark (head, two hands, two feet;
// spectral/shape_matching.h). The scan's hands and feet come unlabelled (which is left is
// not intrinsic), so the four labellings are each given a k0 x k0 functional map with the
// orientation-preserving term (orientation_operator.h), and the labelling whose map has the
// lowest energy is refined by ZoomOut (Melzi et al. 2019) to k1: with the term, a labelling
// that swaps one pair cannot be met by an orientation-preserving map. (Each labelling's
// point map is also scored by the orientation test of symmetry_check.h, for the report.) The final point map then goes
// through checkAndFixSymmetry, which fixes mirrored regions or marks them unreliable.

#include <Eigen/Core>
#include <array>
#include <string>

#include "humanfit/core/progress.h"
#include "humanfit/registration/symmetry_check.h"
#include "humanfit/spectral/shape_matching.h"

namespace humanfit {

struct SpectralInitialisationOptions {
  // Basis sizes: descriptors from 50 eigenpairs, k0 = 20, ZoomOut to k1 = 50 in steps of 5
  // (the map only starts the model fit: on a 100k-point cloud, 20 -> 60 in steps of 4
  // cost 8 s more and gave the same fit). ZoomOut iterates on every template vertex: on
  // 3000 of them (MatchOptions::zoomout_sample_vertices) it takes half the time for 0.8%
  // more geodesic error on a posed body, but it moves the spectral start, and the
  // corpus's hard cases depend on which starts are retried; not yet measured there.
  MatchOptions match = defaultMatchOptions();
  // A region whose orientation score stays below this is not used (symmetry_check.h).
  double reliable_score = 0.6;

  static MatchOptions defaultMatchOptions() {
    MatchOptions options;
    options.descriptor_basis_size = 50;
    options.initial_size = 20;
    options.final_size = 50;
    options.zoomout_step = 5;
    return options;
  }
};

// Checks the match options (validateMatchOptions) and reliable_score finite; throws
// humanfit::Error naming the field. The RegistrationTemplate constructor calls it.
void validateSpectralInitialisationOptions(const SpectralInitialisationOptions& options);

// Landmark vertex indices: head, then the hands, then the feet. On the template they are
// ordered (left hand, right hand, left foot, right foot); on the scan in any order within
// each pair.
using ExtremityVertices = std::array<int, 5>;

struct SpectralCorrespondences {
  // #V_template: the scan working-shape vertex each template vertex maps to, -1 where the
  // symmetry check found the map unreliable.
  Eigen::VectorXi template_to_scan;
  // Scan landmarks relabelled as (head, left hand, right hand, left foot, right foot).
  ExtremityVertices scan_landmarks{};
  std::array<double, 4> labelling_scores{};    // orientation score of each hand/foot labelling
  std::array<double, 4> labelling_energies{};  // its functional map's energy (FunctionalMapSummary)
  SymmetryReport symmetry;
  FunctionalMapSummary estimation;
  ZoomOutResult zoomout;
  double seconds = 0;
  std::string oneLine() const;
};

// Inputs:
//   triples        orientationTriples(model) (template regions, mirror map)
//   template_shape the rest template as a SpectralShape (its eigenbasis is cached on it)
//   scan_shape     the scan's working shape (mesh or point cloud)
//   scan_normals   #V_scan outward unit normals of the working shape
//   template_landmarks, scan_landmarks  see ExtremityVertices
// Throws humanfit::Error on landmarks out of range or mismatched sizes, and whatever the
// eigensolver throws (with its advice) on a degenerate shape.
SpectralCorrespondences spectralCorrespondences(const OrientationTriples& triples, SpectralShape& template_shape,
                                                SpectralShape& scan_shape, const Points& scan_normals,
                                                const ExtremityVertices& template_landmarks,
                                                const ExtremityVertices& scan_landmarks,
                                                const SpectralInitialisationOptions& options = {},
                                                const ProgressCallback& progress = {});

}  // namespace humanfit
