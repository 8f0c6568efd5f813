// Loading and saving body models in the SMPL family's .npz layout (model_io.h).
//
// File layout (C order, numpy shapes):
//   v_template (V,3)          template vertices, metres
//   shapedirs  (V,3,K)        shapedirs[i][c][k] = S(3i+c, k)
//   posedirs   (V,3,9(J-1))   optional; posedirs[i][c][p] = P(3i+c, p)
//   J_regressor (J,V)         dense; stored sparse in memory (exact zeros dropped)
//   weights    (V,J)          dense; stored sparse in memory (exact zeros dropped)
//   kintree_table (2,J)       row 1: joint ids, row 0: each joint's parent id; a parent id
//                             that is no joint's id (SMPL: 4294967295 or -1) marks the root
//   f          (F,3)          faces, any integer dtype
//   joint_names (J,), mirror (V,), shape_std (K,), shape_explained_variance (K,)  optional
// saveBodyModel writes float64 arrays, f as int32, kintree_table as int64 with -1 for the
// root's parent and ids 0..J-1, mirror as int32 and joint_names as unicode.

#include "humanfit/bodymodel/model_io.h"

#include <cmath>
#include <map>
#include <sstream>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/npz.h"

namespace humanfit {
namespace {

using ArrayMap = std::map<std::string, NpyArray>;

// The standard joint names of the SMPL family, used when a file has no joint_names and
// its kinematic tree is exactly the standard one for its joint count.
struct StandardSkeleton {
  std::vector<std::string> names;
  std::vector<int> parents;
};

const std::vector<std::string> kSmplBodyNames = {
    "pelvis",     "left_hip",    "right_hip",    "spine1",     "left_knee",     "right_knee",
    "spine2",     "left_ankle",  "right_ankle",  "spine3",     "left_foot",     "right_foot",
    "neck",       "left_collar", "right_collar", "head",       "left_shoulder", "right_shoulder",
    "left_elbow", "right_elbow", "left_wrist",   "right_wrist"};
const std::vector<int> kSmplBodyParents = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};

// Appends MANO's 15 finger joints (index, middle, pinky, ring, thumb; three each, the
// first of each finger on the wrist) with `prefix` ("left_", "right_", "").
void appendHand(const std::string& prefix, int wrist, StandardSkeleton& skeleton) {
  for (const char* finger : {"index", "middle", "pinky", "ring", "thumb"}) {
    for (int segment = 1; segment <= 3; ++segment) {
      const int previous = static_cast<int>(skeleton.names.size()) - 1;
      skeleton.names.push_back(prefix + finger + std::to_string(segment));
      skeleton.parents.push_back(segment == 1 ? wrist : previous);
    }
  }
}

std::vector<StandardSkeleton> standardSkeletons() {
  std::vector<StandardSkeleton> skeletons;
  // SMPL (24): the body plus one hand joint per wrist.
  StandardSkeleton smpl{kSmplBodyNames, kSmplBodyParents};
  smpl.names.insert(smpl.names.end(), {"left_hand", "right_hand"});
  smpl.parents.insert(smpl.parents.end(), {20, 21});
  skeletons.push_back(smpl);
  // SMPL-H (52): the body plus two MANO hands.
  StandardSkeleton smplh{kSmplBodyNames, kSmplBodyParents};
  appendHand("left_", 20, smplh);
  appendHand("right_", 21, smplh);
  skeletons.push_back(smplh);
  // SMPL-X (55): the body, jaw and eyes on the head, then two MANO hands.
  StandardSkeleton smplx{kSmplBodyNames, kSmplBodyParents};
  smplx.names.insert(smplx.names.end(), {"jaw", "left_eye_smplhf", "right_eye_smplhf"});
  smplx.parents.insert(smplx.parents.end(), {15, 15, 15});
  appendHand("left_", 20, smplx);
  appendHand("right_", 21, smplx);
  skeletons.push_back(smplx);
  // MANO (16): the wrist and one hand.
  StandardSkeleton mano{{"wrist"}, {-1}};
  appendHand("", 0, mano);
  skeletons.push_back(mano);
  return skeletons;
}

std::vector<std::string> defaultJointNames(const std::vector<int>& parents) {
  for (const StandardSkeleton& skeleton : standardSkeletons()) {
    if (skeleton.parents == parents) return skeleton.names;
  }
  std::vector<std::string> names;
  for (std::size_t joint = 0; joint < parents.size(); ++joint) names.push_back("joint_" + std::to_string(joint));
  return names;
}

// ---- reading -------------------------------------------------------------------------

class ModelReader {
 public:
  ModelReader(const std::string& path, ArrayMap arrays) : path_(path), arrays_(std::move(arrays)) {}

  BodyModel read() {
    BodyModel model;
    const NpyArray& template_array = numeric("v_template", {kAny, 3}, "(V, 3)");
    model.template_vertices = Points(template_array.shape[0], 3);
    copyRows(template_array, model.template_vertices.data());

    const NpyArray& shape_array = numeric("shapedirs", {kAny, 3, kAny}, "(V, 3, K)");
    model.shape_directions = blendShapes(shape_array);

    const NpyArray& kintree = numeric("kintree_table", {2, kAny}, "(2, J)");
    model.parents = parents(kintree);

    if (const NpyArray* pose_array = optionalNumeric("posedirs", {kAny, 3, kAny}, "(V, 3, 9(J-1))")) {
      model.pose_directions = PoseDirections(blendShapes(*pose_array));
    }
    if (model.pose_directions.cols() == 0) model.pose_directions.resize(3 * model.numVertices(), 0);

    model.joint_regressor = sparse(numeric("J_regressor", {kAny, kAny}, "(J, V)"));
    model.skinning_weights = sparse(numeric("weights", {kAny, kAny}, "(V, J)"));

    const NpyArray& face_array = numeric("f", {kAny, 3}, "(F, 3)");
    model.faces = Triangles(face_array.shape[0], 3);
    for (std::size_t i = 0; i < face_array.size(); ++i) {
      model.faces.data()[i] = integer(face_array, "f", i);
    }

    if (const NpyArray* names = optional("joint_names")) {
      if (!names->isString() || names->shape.size() != 1) {
        fail("'joint_names' is " + describe(*names) + "; expected (J,) strings");
      }
      model.joint_names = names->strings;
    } else {
      model.joint_names = defaultJointNames(model.parents);
    }
    if (const NpyArray* mirror = optionalNumeric("mirror", {kAny}, "(V,)")) {
      for (std::size_t i = 0; i < mirror->size(); ++i) model.mirror.push_back(integer(*mirror, "mirror", i));
    }
    if (const NpyArray* deviations = optionalNumeric("shape_std", {kAny}, "(K,)")) {
      model.shape_standard_deviations =
          Eigen::Map<const Eigen::VectorXd>(deviations->numbers.data(), static_cast<Eigen::Index>(deviations->size()));
    }
    if (const NpyArray* variance = optionalNumeric("shape_explained_variance", {kAny}, "(K,)")) {
      model.shape_explained_variance =
          Eigen::Map<const Eigen::VectorXd>(variance->numbers.data(), static_cast<Eigen::Index>(variance->size()));
    }
    return model;
  }

 private:
  static constexpr std::size_t kAny = static_cast<std::size_t>(-1);

  [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }

  static std::string describe(const NpyArray& array) {
    return npyShapeString(array.shape) + " " + npyTypeName(array.type);
  }

  const NpyArray* optional(const std::string& key) const {
    auto found = arrays_.find(key);
    return found == arrays_.end() ? nullptr : &found->second;
  }

  const NpyArray& required(const std::string& key) const {
    if (const NpyArray* array = optional(key)) return *array;
    std::string present;
    for (const auto& [name, array] : arrays_) present += (present.empty() ? "" : ", ") + name;
    fail("no array '" + key +
         "', which a body model needs; the file holds: " + (present.empty() ? std::string("nothing") : present));
  }

  // Checks that `array` is numeric with `dims` (kAny: any extent); `layout` is the
  // expected shape for the message.
  const NpyArray& checkNumeric(const NpyArray& array, const std::string& key, const std::vector<std::size_t>& dims,
                               const std::string& layout) const {
    bool matches = !array.isString() && array.shape.size() == dims.size();
    for (std::size_t d = 0; matches && d < dims.size(); ++d) matches = dims[d] == kAny || dims[d] == array.shape[d];
    if (!matches) fail("'" + key + "' is " + describe(array) + "; expected numbers of shape " + layout);
    return array;
  }

  const NpyArray& numeric(const std::string& key, const std::vector<std::size_t>& dims,
                          const std::string& layout) const {
    return checkNumeric(required(key), key, dims, layout);
  }

  const NpyArray* optionalNumeric(const std::string& key, const std::vector<std::size_t>& dims,
                                  const std::string& layout) const {
    const NpyArray* array = optional(key);
    return array ? &checkNumeric(*array, key, dims, layout) : nullptr;
  }

  // Element i of an integer array (any numeric dtype holding whole numbers in int range).
  int integer(const NpyArray& array, const std::string& key, std::size_t i) const {
    const double value = array.numbers[i];
    if (std::floor(value) != value || std::abs(value) > 2147483647.0) {
      std::ostringstream message;
      message.precision(17);
      message << "'" << key << "' element " << i << " is " << value << "; expected an integer index";
      fail(message.str());
    }
    return static_cast<int>(value);
  }

  static void copyRows(const NpyArray& array, double* target) {
    std::copy(array.numbers.begin(), array.numbers.end(), target);
  }

  // (V, 3, K) C-order -> 3V by K: element [i][c][k] is entry (3i + c, k).
  static Eigen::MatrixXd blendShapes(const NpyArray& array) {
    const auto rows = static_cast<Eigen::Index>(array.shape[0] * 3);
    const auto columns = static_cast<Eigen::Index>(array.shape[2]);
    using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    return Eigen::Map<const RowMajorMatrix>(array.numbers.data(), rows, columns);
  }

  static SparseMatrixRowMajor sparse(const NpyArray& array) {
    const auto rows = static_cast<Eigen::Index>(array.shape[0]);
    const auto columns = static_cast<Eigen::Index>(array.shape[1]);
    std::vector<Eigen::Triplet<double>> entries;
    for (Eigen::Index row = 0; row < rows; ++row) {
      for (Eigen::Index column = 0; column < columns; ++column) {
        const double value = array.numbers[static_cast<std::size_t>(row * columns + column)];
        if (value != 0.0) entries.emplace_back(row, column, value);
      }
    }
    SparseMatrixRowMajor matrix(rows, columns);
    matrix.setFromTriplets(entries.begin(), entries.end());
    return matrix;
  }

  // Joint k is column k. Row 1 holds each column's joint id, row 0 its parent's id (as
  // SMPL's own loader reads it); a parent id that is no column's id means "no parent".
  std::vector<int> parents(const NpyArray& kintree) const {
    const std::size_t num_joints = kintree.shape[1];
    std::map<double, int> column_of_id;
    for (std::size_t column = 0; column < num_joints; ++column) {
      const double id = kintree.numbers[num_joints + column];
      if (!column_of_id.emplace(id, static_cast<int>(column)).second) {
        fail("'kintree_table' row 1 lists joint id " + std::to_string(static_cast<long long>(id)) + " twice (columns " +
             std::to_string(column_of_id[id]) + " and " + std::to_string(column) + ")");
      }
    }
    std::vector<int> parents(num_joints, -1);
    for (std::size_t column = 0; column < num_joints; ++column) {
      auto found = column_of_id.find(kintree.numbers[column]);
      if (found != column_of_id.end()) parents[column] = found->second;
    }
    return parents;
  }

  const std::string& path_;
  ArrayMap arrays_;
};

// ---- writing -------------------------------------------------------------------------

NpyArray makeArray(NpyArray::Type type, std::vector<std::size_t> shape) {
  NpyArray result;
  result.type = type;
  result.shape = std::move(shape);
  result.numbers.reserve(result.size());
  return result;
}

// 3V by K -> (V, 3, K) C order, of the given element type.
template <typename Matrix>
NpyArray blendShapeArray(const Matrix& directions, NpyArray::Type type) {
  const auto rows = static_cast<std::size_t>(directions.rows());
  const auto columns = static_cast<std::size_t>(directions.cols());
  NpyArray result = makeArray(type, {rows / 3, 3, columns});
  for (Eigen::Index row = 0; row < directions.rows(); ++row) {
    for (Eigen::Index column = 0; column < directions.cols(); ++column) {
      result.numbers.push_back(directions(row, column));
    }
  }
  return result;
}

NpyArray denseArray(const SparseMatrixRowMajor& matrix) {
  const Eigen::MatrixXd dense = Eigen::MatrixXd(matrix);
  NpyArray result = makeArray(NpyArray::Type::Float64,
                              {static_cast<std::size_t>(dense.rows()), static_cast<std::size_t>(dense.cols())});
  for (Eigen::Index row = 0; row < dense.rows(); ++row) {
    for (Eigen::Index column = 0; column < dense.cols(); ++column) result.numbers.push_back(dense(row, column));
  }
  return result;
}

NpyArray vectorArray(const Eigen::VectorXd& vector) {
  NpyArray result = makeArray(NpyArray::Type::Float64, {static_cast<std::size_t>(vector.size())});
  result.numbers.assign(vector.data(), vector.data() + vector.size());
  return result;
}

}  // namespace

BodyModel loadBodyModel(const std::string& path) {
  BodyModel model = ModelReader(path, readNpz(path)).read();
  validateBodyModel(model, path);
  return model;
}

void saveBodyModel(const BodyModel& model, const std::string& path) {
  validateBodyModel(model, "cannot save " + path + ": the model is invalid");
  const auto num_vertices = static_cast<std::size_t>(model.numVertices());
  const auto num_joints = static_cast<std::size_t>(model.numJoints());
  ArrayMap arrays;

  NpyArray& template_array = arrays["v_template"] = makeArray(NpyArray::Type::Float64, {num_vertices, 3});
  template_array.numbers.assign(model.template_vertices.data(),
                                model.template_vertices.data() + model.template_vertices.size());
  arrays["shapedirs"] = blendShapeArray(model.shape_directions, NpyArray::Type::Float64);
  if (model.hasPoseBlendShapes()) {
    arrays["posedirs"] = blendShapeArray(model.pose_directions, NpyArray::Type::Float32);
  }
  arrays["J_regressor"] = denseArray(model.joint_regressor);
  arrays["weights"] = denseArray(model.skinning_weights);

  NpyArray& kintree = arrays["kintree_table"] = makeArray(NpyArray::Type::Int64, {2, num_joints});
  kintree.numbers.assign(model.parents.begin(), model.parents.end());
  for (std::size_t joint = 0; joint < num_joints; ++joint) kintree.numbers.push_back(static_cast<double>(joint));

  NpyArray& faces = arrays["f"] = makeArray(NpyArray::Type::Int32, {static_cast<std::size_t>(model.numFaces()), 3});
  faces.numbers.assign(model.faces.data(), model.faces.data() + model.faces.size());

  NpyArray& names = arrays["joint_names"] = makeArray(NpyArray::Type::Unicode, {num_joints});
  names.strings = model.joint_names;

  if (!model.mirror.empty()) {
    NpyArray& mirror = arrays["mirror"] = makeArray(NpyArray::Type::Int32, {num_vertices});
    mirror.numbers.assign(model.mirror.begin(), model.mirror.end());
  }
  if (model.shape_standard_deviations.size() > 0) arrays["shape_std"] = vectorArray(model.shape_standard_deviations);
  if (model.shape_explained_variance.size() > 0) {
    arrays["shape_explained_variance"] = vectorArray(model.shape_explained_variance);
  }
  writeNpz(path, arrays, true);
}

}  // namespace humanfit
