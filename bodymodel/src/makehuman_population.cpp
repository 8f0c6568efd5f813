#include "makehuman_population.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "humanfit/core/error.h"
#include "humanfit/core/parallel_for.h"

namespace humanfit {
namespace makehuman {
namespace {

// Variates from the raw 32-bit output of std::mt19937 (whose sequence the standard fixes),
// not from std::*_distribution (whose algorithms it leaves to the library).
class Random {
 public:
  explicit Random(unsigned seed) : generator_(seed) {}
  // Uniform in (0, 1).
  double uniform() { return (static_cast<double>(generator_()) + 0.5) / 4294967296.0; }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  // Standard normal (Box-Muller; uses two uniforms per call).
  double normal() {
    const double radius = std::sqrt(-2.0 * std::log(uniform()));
    return radius * std::cos(2.0 * 3.14159265358979323846 * uniform());
  }
  double exponential() { return -std::log(uniform()); }

 private:
  std::mt19937 generator_;
};

// MakeHuman's height targets reach 1.22 m (female) to 2.45 m (male) over [0, 1] for an
// otherwise average 30-year-old; [0.25, 0.7] gives 1.41..1.88 m (female) and
// 1.54..2.02 m (male), the range of adults (measured with the assets' targets).
constexpr double kLowestHeight = 0.25;
constexpr double kHighestHeight = 0.7;

double clippedNormal(Random& random, double mean, double deviation) {
  return std::clamp(mean + deviation * random.normal(), 0.0, 1.0);
}

double macroValue(const MacroValues& values, const std::string& variable) {
  if (variable == "gender") return values.gender;
  if (variable == "age") return values.age;
  if (variable == "muscle") return values.muscle;
  if (variable == "weight") return values.weight;
  if (variable == "height") return values.height;
  if (variable == "proportions") return values.proportions;
  if (variable == "cupsize") return values.cupsize;
  if (variable == "firmness") return values.firmness;
  throw Error("macro variable '" + variable + "' has no sampled value");
}

// The (label, weight) pairs of one variable of a combination; race is the three weights.
std::vector<std::pair<std::string, double>> labelWeights(const MacroValues& values, const MacroDefinition& macros,
                                                         const std::string& variable) {
  if (variable == "race") {
    const char* const races[3] = {"african", "asian", "caucasian"};
    std::vector<std::pair<std::string, double>> weights;
    for (int r = 0; r < 3; ++r) {
      if (values.race[r] > 0.0) weights.emplace_back(races[r], values.race[r]);
    }
    return weights;
  }
  return macroLabelWeights(macros.variables.at(variable), macroValue(values, variable));
}

}  // namespace

double ageValueOfYears(double years) {
  if (years <= 11.0) return std::max(0.0, 0.1875 * (years - 1.0) / 10.0);
  if (years <= 25.0) return 0.1875 + (0.5 - 0.1875) * (years - 11.0) / 14.0;
  return std::min(1.0, 0.5 + 0.5 * (years - 25.0) / 65.0);
}

std::vector<BodyParameters> sampleBodyParameters(int count, unsigned seed, bool include_children,
                                                 int num_local_modifiers) {
  const double youngest = include_children ? 5.0 : 18.0;
  const double oldest = 90.0;
  const double modifier_probability = 0.3;
  const double modifier_range = 0.5;
  Random random(seed);
  std::vector<BodyParameters> bodies(std::max(0, count));
  for (BodyParameters& body : bodies) {
    MacroValues& macro = body.macro;
    macro.gender = random.uniform();
    macro.age = ageValueOfYears(random.uniform(youngest, oldest));
    macro.muscle = clippedNormal(random, 0.5, 0.2);
    macro.weight = clippedNormal(random, 0.5, 0.2);
    macro.height = random.uniform(kLowestHeight, kHighestHeight);
    macro.proportions = random.uniform();
    macro.cupsize = random.uniform();
    macro.firmness = random.uniform();
    // Dirichlet(1, 1, 1): normalised independent Exp(1) variates.
    double total = 0;
    for (double& race : macro.race) total += race = random.exponential();
    for (double& race : macro.race) race /= total;
    for (int m = 0; m < num_local_modifiers; ++m) {
      if (random.uniform() < modifier_probability) {
        body.local_values.emplace_back(m, random.uniform(-modifier_range, modifier_range));
      }
    }
  }
  return bodies;
}

std::vector<WeightedTarget> bodyTargets(const BodyParameters& body, const MacroDefinition& macros,
                                        const std::vector<LocalModifier>& modifiers, const TargetLibrary& library) {
  std::vector<WeightedTarget> targets;
  for (const MacroCombination& combination : macros.combinations) {
    // Every choice of one label per variable: the target named by the labels gets the
    // product of their weights (a multilinear blend).
    std::vector<std::vector<std::pair<std::string, double>>> choices;
    for (const std::string& variable : combination.variables) {
      choices.push_back(labelWeights(body.macro, macros, variable));
    }
    std::vector<std::size_t> pick(choices.size(), 0);
    bool any = std::all_of(choices.begin(), choices.end(), [](const auto& c) { return !c.empty(); });
    while (any) {
      std::string name = combination.target_prefix;
      double weight = 1.0;
      bool named = true;
      for (std::size_t v = 0; v < choices.size(); ++v) {
        const auto& [label, label_weight] = choices[v][pick[v]];
        if (label.empty()) named = false;
        name += (v == 0 ? "" : "-") + label;
        weight *= label_weight;
      }
      if (named && weight > 0.0 && library.contains(name)) targets.push_back({name, weight});
      // Next combination of picks (odometer order).
      std::size_t v = 0;
      while (v < pick.size() && ++pick[v] == choices[v].size()) pick[v++] = 0;
      any = v < pick.size();
    }
  }
  for (const auto& [index, value] : body.local_values) {
    const LocalModifier& modifier = modifiers.at(index);
    const std::vector<std::string>& names = value < 0 ? modifier.decrease_targets : modifier.increase_targets;
    for (const std::string& name : names) {
      if (value != 0.0) targets.push_back({name, std::abs(value)});
    }
  }
  return targets;
}

MakeHumanShapeAssets readShapeAssets(const std::string& assets_directory) {
  requireAssetsDirectory(assets_directory);
  BaseMesh base_mesh = readBaseMesh(assetPath(assets_directory, "3dobjs/base.obj"));
  const int num_vertices = static_cast<int>(base_mesh.vertices.rows());
  TargetLibrary library(assetPath(assets_directory, "targets"), num_vertices);
  MacroDefinition macros = readMacroDefinition(assetPath(assets_directory, "targets/macrodetails/macro.json"));
  std::vector<LocalModifier> modifiers =
      readLocalModifiers(assetPath(assets_directory, "targets/target.json"), library);
  return MakeHumanShapeAssets{std::move(base_mesh), std::move(macros), std::move(modifiers), std::move(library)};
}

Population composeBodies(const std::vector<BodyParameters>& bodies, MakeHumanShapeAssets& assets,
                         const std::vector<std::vector<int>>& point_vertex_sets, const ProgressCallback& progress) {
  const int count = static_cast<int>(bodies.size());
  std::vector<std::vector<WeightedTarget>> body_targets(count);
  std::set<std::string> needed;
  for (int s = 0; s < count; ++s) {
    body_targets[s] = bodyTargets(bodies[s], assets.macros, assets.modifiers, assets.targets);
    for (const WeightedTarget& target : body_targets[s]) needed.insert(target.name);
  }
  if (progress) progress("reading targets", -1.0);
  assets.targets.load(needed);

  const Points& base = assets.base_mesh.vertices;
  const int num_vertices = static_cast<int>(base.rows());
  const int num_points = static_cast<int>(point_vertex_sets.size());
  Population population;
  population.body_vertices.resize(count, 3 * kBodyVertexCount);
  population.point_positions.resize(count, 3 * num_points);
  parallelFor(count, 1, [&](int begin, int end) {
    std::vector<double> vertices(3 * static_cast<std::size_t>(num_vertices));
    for (int s = begin; s < end; ++s) {
      for (int i = 0; i < num_vertices; ++i) {
        for (int c = 0; c < 3; ++c) vertices[3 * i + c] = base(i, c);
      }
      for (const WeightedTarget& weighted : body_targets[s]) {
        const Target& target = assets.targets.get(weighted.name);
        const float* offset = target.offsets.data();
        for (const int vertex : target.vertices) {
          double* position = &vertices[3 * static_cast<std::size_t>(vertex)];
          position[0] += weighted.weight * offset[0];
          position[1] += weighted.weight * offset[1];
          position[2] += weighted.weight * offset[2];
          offset += 3;
        }
      }
      for (int k = 0; k < 3 * kBodyVertexCount; ++k) {
        population.body_vertices(s, k) = static_cast<float>(vertices[k]);
      }
      for (int p = 0; p < num_points; ++p) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (const int vertex : point_vertex_sets[p]) {
          sum += Eigen::Vector3d(vertices[3 * vertex], vertices[3 * vertex + 1], vertices[3 * vertex + 2]);
        }
        population.point_positions.row(s).segment<3>(3 * p) =
            (sum / static_cast<double>(point_vertex_sets[p].size())).transpose();
      }
      if (progress && begin == 0) progress("sampling bodies", static_cast<double>(s + 1) / end);
    }
  });
  return population;
}

}  // namespace makehuman
}  // namespace humanfit
