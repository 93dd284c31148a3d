#pragma once

// The number formatting that the mission diff's computation (mission_diff.cc) and its text and
// JSON reports (mission_diff_report.cc) share. Private to formats/.

#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Core>

#include "core/common/angles.h"
#include "core/common/typed_id.h"

namespace vantage {
namespace diff_internal {

inline std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}
inline std::string Signed(const char* f, double v) {
  if (std::abs(v) < 1e-12) v = 0.0;
  std::string s = Fmt(f, v);
  if (v >= 0 && s[0] != '-') s = "+" + s;
  if (s == "-0" || s.rfind("-0.", 0) == 0) {
    bool zero = true;
    for (char c : s.substr(1))
      if (c != '0' && c != '.') zero = false;
    if (zero) s = "+" + s.substr(1);
  }
  return s;
}
inline std::string P(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "[%.2f, %.2f, %.2f]", p.x(), p.y(), p.z());
  return buf;
}
inline std::string Deg(double rad) { return Fmt("%.1f", rad * 180.0 / kPi); }
inline std::string Id(ViewpointId id) {
  return id.is_valid() ? std::to_string(id.value()) : "start";
}

}  // namespace diff_internal
}  // namespace vantage
