#pragma once
// Private to formats/: helpers for deterministic JSON. Not a public header.

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace vantage::internal {

using Json = nlohmann::ordered_json;

/// Rounds to a fixed number of decimals so that the printed text does not depend on the last
/// bits of a computation. -0 prints as 0.
inline double Round(double v, int decimals) {
  if (!std::isfinite(v)) return v;
  const double scale = std::pow(10.0, decimals);
  const double r = std::round(v * scale) / scale;
  return r == 0.0 ? 0.0 : r;
}
constexpr int kLengthDecimals = 4;  // 0.1 mm
constexpr int kAngleDecimals = 5;   // 1e-5 rad
constexpr int kRatioDecimals = 6;

inline Json Vec(const Eigen::Vector3d& v, int decimals = kLengthDecimals) {
  return Json::array({Round(v.x(), decimals), Round(v.y(), decimals), Round(v.z(), decimals)});
}

/// Pretty printer for reviewers: objects and arrays are indented, but any object or array
/// whose members are all scalars or small number arrays, and every element of an array of
/// records, is printed on one line. Ends with a newline.
std::string PrettyDump(const Json& j);

/// Reads a vector of three finite numbers or throws InputError(file, "<key> ...").
Eigen::Vector3d ReadVec3(const Json& j, const std::string& key, const std::string& file);

}  // namespace vantage::internal
