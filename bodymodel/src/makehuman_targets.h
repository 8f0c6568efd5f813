#pragma once
// Private to humanfit_bodymodel: MakeHuman morph targets and the rules that combine them.
//  - Target: one targets/**/X.target.gz file (gzip text, lines "index dx dy dz" in
//    decimetres), kept sparse and converted to metres.
//  - TargetLibrary: the names of all target files under targets/, and each file loaded at
//    most once (a cache of sparse offsets).
//  - MacroDefinition: targets/macrodetails/macro.json, i.e. how a macro value (gender, age,
//    ...) splits into weights of the labels of its range parts, and which combinations of
//    labels name a target file (README.md, "How MakeHuman combines macro targets").
//  - LocalModifier: a decr/incr pair of local targets from targets/target.json.

#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace humanfit {
namespace makehuman {

struct Target {
  std::vector<int> vertices;   // moved vertices, in file order
  std::vector<float> offsets;  // 3 per moved vertex (x, y, z), metres
};

// Reads one gzip target file. Throws an Error naming the file and line for a malformed
// line or a vertex index outside 0..num_vertices-1. Blank lines and '#' comments are skipped.
Target readTarget(const std::string& path, int num_vertices);

class TargetLibrary {
 public:
  // Lists every "*.target.gz" below `targets_directory`. A target's name is its path
  // relative to that folder without ".target.gz", e.g. "macrodetails/height/female-old-
  // averagemuscle-maxweight-maxheight".
  TargetLibrary(const std::string& targets_directory, int num_vertices);

  bool contains(const std::string& name) const { return names_.count(name) > 0; }

  // Reads the named targets that are not loaded yet, on up to two threads.
  void load(const std::set<std::string>& names);

  // A loaded target; throws if `name` was not loaded.
  const Target& get(const std::string& name) const;

 private:
  std::string directory_;
  int num_vertices_ = 0;
  std::set<std::string> names_;
  std::map<std::string, std::shared_ptr<const Target>> loaded_;
};

// One part of a macro variable's range: a value in [begin, end] gives weight 1 - t to
// `low_label` and t to `high_label`, t = (value - begin) / (end - begin). An empty label
// names no target.
struct MacroPart {
  double begin = 0;
  double end = 1;
  std::string low_label;
  std::string high_label;
};

struct MacroVariable {
  std::string name;
  std::vector<MacroPart> parts;  // increasing, covering [0, 1]
};

struct MacroCombination {
  std::string name;                    // e.g. "genderagemuscleweightheight"
  std::vector<std::string> variables;  // e.g. gender, age, muscle, weight, height ("race" too)
  std::string target_prefix;           // e.g. "macrodetails/height/"; file = prefix + labels joined by '-'
};

struct MacroDefinition {
  std::map<std::string, MacroVariable> variables;
  std::vector<MacroCombination> combinations;
};

// Reads macro.json. The file's parts carry small safety margins ("lowest": -0.01,
// "highest": 0.1874998, next "lowest": 0.1874999); the nominal part boundaries used for t
// are 0, the midpoints between consecutive parts rounded to 1/64, and 1 (3/16 and 1/2 for
// age), which is MakeHuman's own weighting (e.g. age 0.3 gives child 0.64, young 0.36).
MacroDefinition readMacroDefinition(const std::string& path);

// The labels of `variable` with non-zero weight at `value` (clamped to [0, 1]); the empty
// label is included, with its weight, so a caller can tell "no target" from "weight zero".
std::vector<std::pair<std::string, double>> macroLabelWeights(const MacroVariable& variable, double value);

struct LocalModifier {
  std::string name;                           // e.g. "legs/upperleg-fat-decr-incr"
  std::vector<std::string> decrease_targets;  // target names (both sides if sided)
  std::vector<std::string> increase_targets;
};

// The decr/incr modifiers of targets/target.json in the body regions used for the shape
// population: arms, legs, torso, hip, stomach, buttocks, pelvis, neck, and head shape
// (scale, fat, age; not its translations and angles, which move the head rigidly like a
// pose). Face details, hands, feet, genitals and asymmetries (asym/) are left out. A sided
// modifier applies the same value to left and right. Throws if a listed file is absent.
std::vector<LocalModifier> readLocalModifiers(const std::string& path, const TargetLibrary& library);

}  // namespace makehuman
}  // namespace humanfit
