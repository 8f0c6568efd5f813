#pragma once
// ZoomOut (Melzi, Ren, Rodola, Sharma, Wonka, Ovsjanikov 2019, "ZoomOut: Spectral
// Upsampling for Efficient Shape Correspondence", Algorithm 1): starting from a k0 x k0
// functional map, alternately convert to a point map and back to a functional map one
// size larger, up to k1 x k1. For human bodies start near k0 = 20: smaller starts flip
// front/back and left/right.

#include <Eigen/Core>
#include <string>

#include "humanfit/core/progress.h"
#include "humanfit/spectral/eigenpairs.h"

namespace humanfit {

struct ZoomOutOptions {
  int final_size = 100;  // k1; both bases need at least this many eigenpairs
  int step = 1;          // basis growth per iteration (1 as in the paper; larger is faster)
  // 0: every iteration maps every source vertex. Else (when the source has more) the
  // iterations map an evenly strided subset of this many source vertices, each functional
  // map being the mass-weighted least-squares fit Phi_s[S] C = Phi_t[pi(S)] on the subset;
  // only the final point map is searched for every source vertex.
  int sample_vertices = 0;
};

// Checks final_size >= 1, step >= 1 and sample_vertices >= 0; throws humanfit::Error naming the field. zoomOut
// calls it (and checks final_size against the initial map and the bases itself).
void validateZoomOutOptions(const ZoomOutOptions& options);

struct ZoomOutResult {
  Eigen::MatrixXd functional_map;  // k1 by k1, convention of functional_map.h
  Eigen::VectorXi point_map;       // #V_s target vertices, from the final functional map
  int iterations = 0;
  double seconds = 0;
  std::string oneLine() const;
};

// Inputs:
//   initial_map   k0 x k0 functional map (k0 <= final_size), e.g. from estimateFunctionalMap
//   source, target eigenbases with >= final_size pairs; source_mass the source mass matrix
// Throws humanfit::Error when the bases are too small or the options invalid.
ZoomOutResult zoomOut(const Eigen::MatrixXd& initial_map, const Eigenbasis& source, const SparseMatrix& source_mass,
                      const Eigenbasis& target, const ZoomOutOptions& options = {},
                      const ProgressCallback& progress = {});

}  // namespace humanfit
