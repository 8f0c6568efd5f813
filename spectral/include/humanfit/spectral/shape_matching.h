#pragma once
// The whole spectral matching stage between two shapes: eigenbases, descriptors (WKS and
// landmark wave-kernel maps), functional map estimation at size k0, ZoomOut to k1, and
// the point-to-point map. The building blocks are in descriptors.h, functional_map.h,
// map_conversion.h and zoomout.h.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "humanfit/core/progress.h"
#include "humanfit/spectral/descriptors.h"
#include "humanfit/spectral/functional_map.h"
#include "humanfit/spectral/spectral_shape.h"
#include "humanfit/spectral/zoomout.h"

namespace humanfit {

struct MatchOptions {
  // Eigenpairs the descriptors are computed from.
  int descriptor_basis_size = 50;
  // k0: size of the estimated functional map (ZoomOut start); ~20 for human bodies.
  int initial_size = 20;
  // k1: ZoomOut end; the shapes' eigenbases are computed up to max(k1, descriptor_basis_size).
  int final_size = 100;
  int zoomout_step = 1;
  // ZoomOut's iterations on this many strided source vertices (ZoomOutOptions); 0: all.
  int zoomout_sample_vertices = 0;
  // WKS energies per descriptor, of which every descriptor_subsample-th is used (for the
  // signature itself and for each landmark's wave-kernel map).
  DescriptorOptions descriptors;
  int descriptor_subsample = 5;
  // With the orientation term: left-right symmetric descriptors (the WKS) cannot tell a map
  // from its mirror image, the term can. It needs both shapes' outward normals (a mesh's
  // winding, or a cloud's own normals); set its weight to 0 for a cloud without them.
  FunctionalMapOptions functional_map = defaultFunctionalMapOptions();
  EigenpairOptions eigenpairs;

  static FunctionalMapOptions defaultFunctionalMapOptions() {
    FunctionalMapOptions options;
    options.orientation_weight = 0.1;
    return options;
  }
};

// Checks 2 <= initial_size <= final_size, descriptor_basis_size >= 2, zoomout_step and
// descriptor_subsample >= 1, zoomout_sample_vertices >= 0, and the nested descriptor, functional-map and eigenpair
// options (eigenpairs.count is not checked: matchShapes sets it to the basis size);
// throws humanfit::Error naming the field. matchShapes calls it.
void validateMatchOptions(const MatchOptions& options);

struct MatchResult {
  Eigen::VectorXi point_map;               // #V_s target vertex per source vertex
  Eigen::MatrixXd initial_functional_map;  // k0 x k0
  Eigen::MatrixXd functional_map;          // k1 x k1 after ZoomOut
  FunctionalMapSummary estimation;
  ZoomOutResult zoomout;  // (its point_map equals point_map)
  std::string oneLine() const;
};

// The descriptors matchShapes pairs: the WKS (every descriptor_subsample-th energy), then one
// block of the same width per landmark, its wave-kernel map. #V by (1 + #landmarks) blocks.
Eigen::MatrixXd matchingDescriptors(const Eigenbasis& basis, const std::vector<int>& landmarks,
                                    const MatchOptions& options);

// Inputs:
//   source, target  shapes (their eigenbases are computed and cached on them)
//   landmarks       corresponding (source vertex, target vertex) pairs; may be empty
// Throws humanfit::Error on invalid options or landmarks.
MatchResult matchShapes(SpectralShape& source, SpectralShape& target, const std::vector<std::pair<int, int>>& landmarks,
                        const MatchOptions& options = {}, const ProgressCallback& progress = {});

}  // namespace humanfit
