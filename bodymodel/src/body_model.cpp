// BodyModel helpers and the validation of its invariants (body_model.h).

#include "humanfit/bodymodel/body_model.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

// Weight rows must sum to one this closely (float32 files carry ~1e-7 rounding).
constexpr double kWeightSumTolerance = 1e-4;
// Regressor rows are averages of vertices: SMPL's rows sum to one within ~1e-6.
constexpr double kRegressorSumTolerance = 1e-3;

std::string number(double value) {
  std::ostringstream stream;
  stream.precision(6);
  stream << value;
  return stream.str();
}

class Validator {
 public:
  Validator(const BodyModel& model, const std::string& source) : model_(model), source_(source) {}

  void run() {
    const int num_vertices = model_.numVertices();
    const int num_joints = model_.numJoints();
    if (num_vertices == 0) fail("the template (v_template) has no vertices");
    if (num_joints == 0) fail("the kinematic tree (kintree_table) has no joints");
    checkFinite(model_.template_vertices, "the template (v_template)", "vertex", "coordinate");
    checkFaces();
    checkShapeDirections();
    checkPoseDirections();
    checkParents();
    checkSkinningWeights();
    checkJointRegressor();
    checkJointNames();
    checkMirror();
    checkShapeStatistics();
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw Error(source_ + ": " + what); }

  // Throws at the first non-finite entry, naming its row and column by `row_label` and
  // `column_label` ("vertex", "coordinate").
  template <typename Matrix>
  void checkFinite(const Matrix& matrix, const std::string& name, const std::string& row_label,
                   const std::string& column_label) const {
    for (Eigen::Index row = 0; row < matrix.rows(); ++row) {
      for (Eigen::Index column = 0; column < matrix.cols(); ++column) {
        if (!std::isfinite(matrix(row, column))) {
          fail(name + " has a non-finite value " + number(matrix(row, column)) + " at " + row_label + " " +
               std::to_string(row) + ", " + column_label + " " + std::to_string(column));
        }
      }
    }
  }

  void checkFaces() const {
    const int num_vertices = model_.numVertices();
    for (int face = 0; face < model_.numFaces(); ++face) {
      for (int corner = 0; corner < 3; ++corner) {
        const int vertex = model_.faces(face, corner);
        if (vertex < 0 || vertex >= num_vertices) {
          fail("face " + std::to_string(face) + " (f) refers to vertex " + std::to_string(vertex) + " of " +
               std::to_string(num_vertices));
        }
      }
    }
  }

  // Rows of a 3#V-row blend shape matrix, reported in vertices as the file stores them.
  void checkBlendShapeRows(Eigen::Index rows, const std::string& name) const {
    const int num_vertices = model_.numVertices();
    if (rows == 3 * static_cast<Eigen::Index>(num_vertices)) return;
    if (rows % 3 == 0) {
      fail(name + " has " + std::to_string(rows / 3) + " rows of vertices but the template (v_template) has " +
           std::to_string(num_vertices));
    }
    fail(name + " has " + std::to_string(rows) + " rows; expected 3 per vertex = " + std::to_string(3 * num_vertices));
  }

  void checkShapeDirections() const {
    checkBlendShapeRows(model_.shape_directions.rows(), "shape directions (shapedirs)");
    checkFinite(model_.shape_directions, "shape directions (shapedirs)", "row", "component");
  }

  void checkPoseDirections() const {
    const PoseDirections& directions = model_.pose_directions;
    if (directions.cols() == 0) return;  // no pose blend shapes
    checkBlendShapeRows(directions.rows(), "pose directions (posedirs)");
    const int num_joints = model_.numJoints();
    const Eigen::Index expected = 9 * static_cast<Eigen::Index>(num_joints - 1);
    if (directions.cols() != expected) {
      fail("pose directions (posedirs) have " + std::to_string(directions.cols()) + " columns; expected 9 x (" +
           std::to_string(num_joints) + " joints - 1) = " + std::to_string(expected) +
           ", or 0 for no pose blend shapes");
    }
    checkFinite(directions, "pose directions (posedirs)", "row", "column");
  }

  void checkParents() const {
    const std::vector<int>& parents = model_.parents;
    if (parents[0] != -1) {
      fail("joint 0 must be the root (parent -1) but its parent is " + std::to_string(parents[0]) + " (kintree_table)");
    }
    for (std::size_t joint = 1; joint < parents.size(); ++joint) {
      const int parent = parents[joint];
      if (parent < 0) {
        fail("joint " + std::to_string(joint) +
             " has no parent (kintree_table); only joint 0, the "
             "root, may have none");
      }
      if (parent >= static_cast<int>(joint)) {
        fail("parent of joint " + std::to_string(joint) + " is " + std::to_string(parent) +
             " (must be a lower index; kintree_table)");
      }
    }
  }

  void checkSkinningWeights() const {
    const SparseMatrixRowMajor& weights = model_.skinning_weights;
    const int num_vertices = model_.numVertices();
    const int num_joints = model_.numJoints();
    if (weights.rows() != num_vertices || weights.cols() != num_joints) {
      fail("skinning weights (weights) are " + std::to_string(weights.rows()) + "x" + std::to_string(weights.cols()) +
           "; expected " + std::to_string(num_vertices) + " vertices x " + std::to_string(num_joints) + " joints");
    }
    for (int vertex = 0; vertex < num_vertices; ++vertex) {
      double sum = 0.0;
      for (SparseMatrixRowMajor::InnerIterator it(weights, vertex); it; ++it) {
        const std::string where = "vertex " + std::to_string(vertex) + ", joint " + std::to_string(it.col());
        if (!std::isfinite(it.value())) fail("skinning weights (weights) have a non-finite entry at " + where);
        if (it.value() < 0.0) {
          fail("skinning weights (weights) have a negative entry " + number(it.value()) + " at " + where);
        }
        sum += it.value();
      }
      if (std::abs(sum - 1.0) > kWeightSumTolerance) {
        fail("skinning weights (weights) row " + std::to_string(vertex) + " sums to " + number(sum) +
             " (expected 1 within " + number(kWeightSumTolerance) + ")");
      }
    }
  }

  void checkJointRegressor() const {
    const SparseMatrixRowMajor& regressor = model_.joint_regressor;
    const int num_vertices = model_.numVertices();
    const int num_joints = model_.numJoints();
    if (regressor.rows() != num_joints || regressor.cols() != num_vertices) {
      fail("the joint regressor (J_regressor) is " + std::to_string(regressor.rows()) + "x" +
           std::to_string(regressor.cols()) + "; expected " + std::to_string(num_joints) + " joints x " +
           std::to_string(num_vertices) + " vertices");
    }
    for (int joint = 0; joint < num_joints; ++joint) {
      double sum = 0.0;
      for (SparseMatrixRowMajor::InnerIterator it(regressor, joint); it; ++it) {
        if (!std::isfinite(it.value())) {
          fail("the joint regressor (J_regressor) has a non-finite entry at joint " + std::to_string(joint) +
               ", vertex " + std::to_string(it.col()));
        }
        sum += it.value();
      }
      if (std::abs(sum - 1.0) > kRegressorSumTolerance) {
        fail("J_regressor row " + std::to_string(joint) + " sums to " + number(sum) + " (expected 1 within " +
             number(kRegressorSumTolerance) + ": each joint is a weighted average of vertices)");
      }
    }
  }

  void checkJointNames() const {
    const std::vector<std::string>& names = model_.joint_names;
    if (static_cast<int>(names.size()) != model_.numJoints()) {
      fail("there are " + std::to_string(names.size()) + " joint names (joint_names) for " +
           std::to_string(model_.numJoints()) + " joints");
    }
    std::map<std::string, std::size_t> first_index;
    for (std::size_t joint = 0; joint < names.size(); ++joint) {
      if (names[joint].empty()) fail("joint " + std::to_string(joint) + " has an empty name (joint_names)");
      auto [found, inserted] = first_index.emplace(names[joint], joint);
      if (!inserted) {
        fail("joints " + std::to_string(found->second) + " and " + std::to_string(joint) + " are both named '" +
             names[joint] + "' (joint_names)");
      }
    }
  }

  void checkMirror() const {
    const std::vector<int>& mirror = model_.mirror;
    if (mirror.empty()) return;
    const int num_vertices = model_.numVertices();
    if (static_cast<int>(mirror.size()) != num_vertices) {
      fail("the mirror map (mirror) has " + std::to_string(mirror.size()) + " entries for " +
           std::to_string(num_vertices) + " vertices");
    }
    for (int vertex = 0; vertex < num_vertices; ++vertex) {
      if (mirror[vertex] < 0 || mirror[vertex] >= num_vertices) {
        fail("the mirror of vertex " + std::to_string(vertex) + " (mirror) is vertex " +
             std::to_string(mirror[vertex]) + " of " + std::to_string(num_vertices));
      }
    }
  }

  void checkShapeStatistics() const {
    const int num_components = model_.numShapeComponents();
    const std::pair<const Eigen::VectorXd*, std::string> vectors[] = {
        {&model_.shape_standard_deviations, "shape standard deviations (shape_std)"},
        {&model_.shape_explained_variance, "shape explained variance (shape_explained_variance)"}};
    for (const auto& [vector, name] : vectors) {
      if (vector->size() == 0) continue;
      if (vector->size() != num_components) {
        fail(name + " have " + std::to_string(vector->size()) + " entries for " + std::to_string(num_components) +
             " shape components");
      }
      for (Eigen::Index k = 0; k < vector->size(); ++k) {
        if (!std::isfinite((*vector)(k)) || (*vector)(k) < 0.0) {
          fail(name + " have an entry " + number((*vector)(k)) + " at component " + std::to_string(k) +
               " (expected a finite, non-negative value)");
        }
      }
    }
  }

  const BodyModel& model_;
  const std::string& source_;
};

}  // namespace

int BodyModel::jointIndex(const std::string& name) const {
  for (std::size_t joint = 0; joint < joint_names.size(); ++joint) {
    if (joint_names[joint] == name) return static_cast<int>(joint);
  }
  std::string known;
  for (const std::string& joint_name : joint_names) known += (known.empty() ? "" : ", ") + joint_name;
  throw Error("no joint named '" + name + "'; the model's joints are: " + known);
}

void validateBodyModel(const BodyModel& model, const std::string& source) { Validator(model, source).run(); }

TriangleMesh templateMesh(const BodyModel& model) {
  TriangleMesh mesh;
  mesh.vertices = model.template_vertices;
  mesh.faces = model.faces;
  return mesh;
}

bool isFingerJoint(const std::string& joint_name) {
  for (const char* prefix : {"thumb_", "index_", "middle_", "ring_", "pinky_"}) {
    if (joint_name.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

std::vector<int> dominantJoints(const BodyModel& model) {
  std::vector<int> joints(model.skinning_weights.rows(), -1);
  for (Eigen::Index v = 0; v < model.skinning_weights.rows(); ++v) {
    double best = -1.0;
    for (SparseMatrixRowMajor::InnerIterator it(model.skinning_weights, v); it; ++it) {
      if (it.value() > best) {
        best = it.value();
        joints[v] = static_cast<int>(it.col());
      }
    }
  }
  return joints;
}

namespace {

const char* modelFromEnvironment() {
  const char* from_environment = std::getenv("HUMANFIT_MODEL");
  return from_environment != nullptr && from_environment[0] != '\0' ? from_environment : nullptr;
}

}  // namespace

std::vector<std::string> defaultModelLocations() {
  std::vector<std::string> locations;
  std::error_code error;
  const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) locations.push_back((program.parent_path() / HUMANFIT_MODEL_FROM_PROGRAM).lexically_normal().string());
  for (const std::string location : {HUMANFIT_BUILD_TREE_MODEL, HUMANFIT_INSTALLED_MODEL}) {
    if (std::find(locations.begin(), locations.end(), location) == locations.end()) locations.push_back(location);
  }
  return locations;
}

std::string defaultModelPath() {
  if (const char* from_environment = modelFromEnvironment()) return from_environment;
  const std::vector<std::string> locations = defaultModelLocations();
  std::string looked;
  for (const std::string& location : locations) {
    std::error_code error;
    if (std::filesystem::is_regular_file(location, error)) return location;
    looked += "\n  " + location;
  }
  throw Error("no default model: HUMANFIT_MODEL is not set and none of these exists:" + looked +
              "\nBuild it with `cmake --build build` (target default_model) and install it with "
              "`cmake --install build`, set HUMANFIT_MODEL, or name a model file");
}

std::string modelPathOrDefault(const std::string& path) {
  if (!path.empty()) return path;
  const std::string default_path = defaultModelPath();
  if (modelFromEnvironment() != nullptr && !std::ifstream(default_path)) {
    throw Error("the model named by HUMANFIT_MODEL, '" + default_path + "', does not exist");
  }
  return default_path;
}

}  // namespace humanfit
