#pragma once
// Reading and writing body models in the SMPL family's .npz layout:
//   v_template (V,3), shapedirs (V,3,K), posedirs (V,3,9(J-1)) [optional],
//   J_regressor (J,V), weights (V,J), kintree_table (2,J), f (F,3)
// float32 or float64 (any integer type for f and kintree_table), stored or deflated zip
// members, so the published SMPL, SMPL-H, SMPL-X and MANO files (converted from .pkl by
// scripts/smpl_pkl_to_npz.py) load. humanfit's own extra keys, all optional:
//   joint_names (J,) unicode, mirror (V,) integer, shape_std (K,), shape_explained_variance (K,).

#include <string>

#include "humanfit/bodymodel/body_model.h"

namespace humanfit {

// Loads and validates (validateBodyModel) a model; throws humanfit::Error that names the
// file and the array, and says what was expected and what was found.
BodyModel loadBodyModel(const std::string& path);

// Writes the model as a deflated .npz with the keys above, atomically (a temporary file
// in the same folder, then renamed), so a failed write never leaves a partial file.
void saveBodyModel(const BodyModel& model, const std::string& path);

}  // namespace humanfit
