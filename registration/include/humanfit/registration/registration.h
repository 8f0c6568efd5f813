#pragma once
// The registration pipeline end to end (FARM, Marin et al. 2020; docs/ARCHITECTURE.md,
// "One registration, step by step"):
//
//   1. preprocess   clean, scale, orient normals, working shape   (scan_preprocessing.h)
//   2. landmarks    five extremities on template and scan         (extremities.h)
//   3. spectral     template-to-scan map, symmetry fixed          (spectral_initialisation.h)
//   4. fit          the model fitted to the map's correspondences; that fit and the
//                   canonical poses placed by a rotation search are the start hypotheses,
//                   each coarse-fitted and ranked by one score (start_hypotheses.h); the
//                   best full_fits are fitted by chamfer (fitting/fitter.h), at once on
//                   the registration's threads, with pose prior, shape prior and joint
//                   limits, and the lowest score kept
//   5. refine       non-rigid refinement of the fitted mesh       (nonrigid_refinement.h),
//                   optionally on a Loop-subdivided template      (loop_subdivision.h)
//   6. self-check   ok, suspect or failed, with reasons           (self_check.h); when not
//                   ok, up to retry_fits further hypotheses go through 4-6; when the best
//                   is still not ok on a whole scan, its limbs are searched
//                   (limb_search.h) and the best full_fits limb starts go through 4-6;
//                   the best result (status, then score) is kept
//
// Partial scans (partial_scan.h): a scan given as partial or found one-sided after step 1
// skips steps 2-3, and its fits, refinement and self-check pull and judge the body only
// where the scan could have seen it. A scan found partial only by the first self-check (the
// body explains the scan, but much of the body has no scan near it: a crop) is refined and
// checked again that way.
//
// Each step is a library call of its own; registerScan chains them. Steps can be skipped
// or replaced through RegistrationOptions: given landmarks replace steps 2-3 and the
// hypotheses (the fit starts from the similarity that best maps the landmark vertices onto
// their positions); a given initial fit replaces steps 2-4's starts (the chamfer fit
// starts there); Initialisation::Alignment skips steps 2-3 (the canonical poses remain);
// hypotheses = false fits the single start (the map's, or the fitter's own alignment of
// the rest pose); refine = false stops after step 4 (the self-check still runs).
//
// Frames: every stage works on the preprocessed scan (metres, PreparedScan::scale times the
// input). The meshes of RegistrationResult are mapped back to the input's coordinates
// (divided by the scale); the body parameters describe the body in metres.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/mesh.h"
#include "humanfit/core/progress.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/registration/extremities.h"
#include "humanfit/registration/limb_search.h"
#include "humanfit/registration/nonrigid_refinement.h"
#include "humanfit/registration/partial_scan.h"
#include "humanfit/registration/scan_preprocessing.h"
#include "humanfit/registration/self_check.h"
#include "humanfit/registration/spectral_initialisation.h"
#include "humanfit/registration/start_hypotheses.h"

namespace humanfit {

enum class Initialisation {
  Spectral,   // steps 2-3: extremities, functional map, symmetry check (FARM)
  Alignment,  // no spectral stage: the canonical poses' starts only
};
// "spectral" or "alignment". Throws humanfit::Error listing the names.
Initialisation parseInitialisation(const std::string& name);
std::string initialisationName(Initialisation initialisation);

struct RegistrationOptions {
  PreprocessOptions preprocess;
  PartialMode partial = PartialMode::Auto;
  PartialDetectionOptions partial_detection;
  ExtremityOptions extremities;
  SpectralInitialisationOptions spectral;
  Initialisation initialisation = Initialisation::Spectral;
  // Step 4a: the fit to the spectral map's correspondences (template vertex -> scan point,
  // an evenly strided subset of at most max_map_correspondences reliable ones) as landmarks
  // with a robust loss, plus the chamfer terms at a lower weight.
  FitOptions correspondence_fit = defaultCorrespondenceFit();
  int max_map_correspondences = 1500;
  // Step 4b: the start hypotheses and the chamfer fit (fitter.h defaults).
  bool hypotheses = true;
  HypothesisOptions hypothesis;
  // The best-ranked hypothesis is taken to the chamfer fit, and with it up to full_fits - 1
  // more whose coarse score is within full_fit_margin of the best's; the limb search's
  // starts likewise.
  int full_fits = 2;  // >= 1
  double full_fit_margin = 0.15;
  int retry_fits = 2;  // further hypotheses tried when the self-check is not ok (>= 0)
  // The limb search of a whole scan's result that the self-check did not call ok.
  bool limb_search = true;
  LimbSearchOptions limb_search_options;  // its num_threads is replaced by this one's num_threads
  FitOptions chamfer_fit;
  // Step 5.
  bool refine = true;
  int subdivision_levels = 0;  // Loop subdivisions of the fitted mesh before refinement (0-2)
  NonrigidOptions refinement;
  // Step 6: the self-check of the result (self_check.h).
  SelfCheckOptions self_check;
  // Replacements (see the file comment). Landmark positions are in the scan's input units.
  std::map<int, Eigen::Vector3d> landmarks;   // model vertex -> scan position
  std::optional<BodyParameters> initial_fit;  // in metres, the preprocessed scan's frame
  int num_threads = 2;

  static FitOptions defaultCorrespondenceFit();
};

// What the pipeline needs of the model, computed once and shared by many registrations
// (batch runs, several threads): the template, its spectral shape with the eigenbasis
// computed up front (so concurrent registrations only read it), its ordered extremities
// and the orientation triples of the symmetry check.
class RegistrationTemplate {
 public:
  // Throws humanfit::Error when the model is unusable (no faces) or its eigenpairs fail.
  RegistrationTemplate(const BodyModel& model, const SpectralInitialisationOptions& spectral = {},
                       const ExtremityOptions& extremity_options = {});
  const BodyModel& model() const { return model_; }
  const TriangleMesh& mesh() const { return mesh_; }
  SpectralShape& spectralShape() const { return *shape_; }
  const Extremities& extremities() const { return extremities_; }
  const OrientationTriples& triples() const { return triples_; }
  double seconds() const { return seconds_; }

 private:
  const BodyModel& model_;
  TriangleMesh mesh_;
  std::unique_ptr<SpectralShape> shape_;
  Extremities extremities_;
  OrientationTriples triples_;
  double seconds_ = 0;
};

struct StageTiming {
  std::string name;
  double seconds = 0;
  std::string detail;  // one line of what the stage did
};

// The options a partial scan is registered with: the fits' partial mode, refinement that
// pulls only vertices within 3 cm of the scan and holds the
// unpaired ones at the fit (unpaired_anchor_weight 1), the partial self-check and score.
RegistrationOptions partialRegistrationOptions(RegistrationOptions options);

// Distances of the scan's points to a surface: input units.
struct DistanceStatistics {
  double mean = 0, median = 0, p95 = 0, max = 0;
  int count = 0;
};
DistanceStatistics distanceStatistics(const Eigen::VectorXd& distances);

struct RegistrationResult {
  PreparedScan scan;    // the preprocessed scan every stage worked on
  PartialScan partial;  // whether the scan was treated as partial, and why
  std::optional<ExtremityResult> scan_extremities;
  std::optional<SpectralCorrespondences> spectral;
  std::optional<FitResult> correspondence_fit;
  std::vector<StartHypothesis> hypotheses;   // ranked best first (empty for a single start)
  std::string chosen_start;                  // a hypothesis' name, "alignment", "landmarks" or "initial fit"
  FitResult fit;                             // the final model fit (chamfer)
  double score = 0.0;                        // its fitScore (start_hypotheses.h)
  std::optional<NonrigidResult> refinement;  // absent with refine = false
  BodyParameters parameters;                 // of the fit, metres
  TriangleMesh fitted;                       // the fitted model, input coordinates
  TriangleMesh registered;                   // the refined mesh (model topology, or subdivided), input coordinates
  // Distances to `fitted` and `registered` of the input points preprocessing kept (the
  // others, set aside as duplicates or small components, count in set_aside_points), and
  // of every input point.
  DistanceStatistics fitted_distances;
  DistanceStatistics registered_distances;
  DistanceStatistics registered_distances_all_input;
  int set_aside_points = 0;
  SelfCheck check;  // on the preprocessed scan (metres)
  std::vector<StageTiming> stages;
  double seconds = 0;
  std::string summary() const;  // one line per stage
};

// Throws humanfit::Error naming the first field out of range: RegistrationOptions' own
// (subdivision_levels, full_fits, retry_fits, max_map_correspondences, full_fit_margin,
// num_threads) and those of the nested options a registration with these settings uses
// (preprocess, partial_detection, self_check; extremities and spectral for the spectral
// initialisation, hypothesis with hypotheses, refinement with refine). The two FitOptions
// depend on the model: the fitters check them (validateFitOptions). registerScan calls it.
void validateRegistrationOptions(const RegistrationOptions& options);

// Registers a scan (vertices, faces when a mesh, optional normals) to the model.
// Throws humanfit::Error on bad input (see each stage) or invalid options.
RegistrationResult registerScan(const RegistrationTemplate& model_template, const TriangleMesh& scan,
                                const RegistrationOptions& options = {}, const ProgressCallback& progress = {});

// The stages as separate calls (registerScan chains them).
// Step 2 on the scan: its extremities (indices into prepared.working).
ExtremityResult scanExtremities(const PreparedScan& prepared, const ExtremityOptions& options = {});
// Step 3: the map on the working shape, as template vertex -> cleaned scan vertex (-1
// where unreliable).
SpectralCorrespondences spectralStage(const RegistrationTemplate& model_template, const PreparedScan& prepared,
                                      const Extremities& scan_extremities,
                                      const SpectralInitialisationOptions& options = {},
                                      const ProgressCallback& progress = {});
// Step 4a: the fit to (template vertex -> scan position) correspondences. The start is the
// similarity (Umeyama 1991, no scale) that best maps the rest template's vertices onto
// their positions, re-estimated once without the worst 20% of the pairs.
// Throws humanfit::Error with fewer than 3 correspondences.
FitResult fitToCorrespondences(const BodyModel& model, const PreparedScan& prepared,
                               const std::map<int, Eigen::Vector3d>& correspondences, const FitOptions& options,
                               const ProgressCallback& progress = {});

}  // namespace humanfit
