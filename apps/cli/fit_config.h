#pragma once
// Reading the JSON files the fit and register commands take: FitOptions overrides
// (--config) and landmarks (--landmarks).

#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/robust_loss.h"

namespace humanfit::cli {

// The keys applyFitConfig accepts, for --help.
extern const char* const kConfigHelp;

// The parsed file; throws humanfit::Error naming the file when it is missing or not JSON.
nlohmann::json readJsonFile(const std::string& path);

// `options` with the fields of the JSON object `config` replaced (kConfigHelp lists the
// keys); `where` names the object in error messages. An unknown key is an error.
void applyFitConfig(const nlohmann::json& config, const std::string& where, FitOptions& options);

// Reads value (a JSON value at `where`) into `field`, or throws naming `where` and the type.
template <typename T>
void readField(const nlohmann::json& value, const std::string& where, T& field) {
  if constexpr (std::is_same<T, std::vector<std::string>>::value) {
    if (!value.is_array()) throw humanfit::Error(where + ": expected a list of strings, got " + value.dump());
    T list;
    for (const nlohmann::json& item : value) {
      if (!item.is_string()) throw humanfit::Error(where + ": expected a list of strings, got " + value.dump());
      list.push_back(item.get<std::string>());
    }
    field = list;
    return;
  } else {
    const bool ok = std::is_same<T, bool>::value          ? value.is_boolean()
                    : std::is_same<T, std::string>::value ? value.is_string()
                    : std::is_integral<T>::value          ? value.is_number_integer()
                                                          : value.is_number();
    if (!ok) {
      const char* expected = std::is_same<T, bool>::value          ? "true or false"
                             : std::is_same<T, std::string>::value ? "a string"
                             : std::is_integral<T>::value          ? "an integer"
                                                                   : "a number";
      throw humanfit::Error(where + ": expected " + expected + ", got " + value.dump());
    }
    field = value.get<T>();
  }
}

// A loss name of robust_loss.h's zoo at `where` into `field`, or throws naming `where`.
inline void readField(const nlohmann::json& value, const std::string& where, LossType& field) {
  std::string name;
  readField(value, where, name);
  try {
    field = parseLossType(name);
  } catch (const humanfit::Error& error) {
    throw humanfit::Error(where + ": " + error.what());
  }
}

// FitOptions with the fields a --config file names replaced.
FitOptions readFitConfig(const std::string& path);

// Landmarks file: {"VERTEX": [x, y, z], ...}, VERTEX a model vertex index, the position in
// the scan's coordinates. Throws humanfit::Error naming the file and the entry.
std::map<int, Eigen::Vector3d> readLandmarks(const std::string& path, const BodyModel& model);

}  // namespace humanfit::cli
