#include "core/sim/faults.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace vantage {
namespace {

// What the ARG of each kind is.
enum class ArgKind { kDuration, kDistance, kCount, kIndex, kNone };

struct KindInfo {
  FaultKind kind;
  const char* name;
  ArgKind arg;
  const char* help;
};

constexpr KindInfo kKinds[] = {
    {FaultKind::kLidarDropout, "lidar-dropout", ArgKind::kDuration,
     "lidar-dropout@T:D     no LiDAR scan (and so no person track) for D s"},
    {FaultKind::kLidarNan, "lidar-nan", ArgKind::kDuration,
     "lidar-nan@T:D         every LiDAR point is NaN for D s"},
    {FaultKind::kLidarZeroRange, "lidar-zero", ArgKind::kDuration,
     "lidar-zero@T:D        every LiDAR point at zero range for D s"},
    {FaultKind::kLidarWrongPose, "lidar-pose", ArgKind::kDuration,
     "lidar-pose@T:D        scans registered 1 m and 30 deg off the true pose for D s"},
    {FaultKind::kOdometryJump, "odom-jump", ArgKind::kDistance,
     "odom-jump@T:D         the position estimate jumps D m east (+x) at T and stays off"},
    {FaultKind::kStateInvalid, "state-invalid", ArgKind::kDuration,
     "state-invalid@T:D     the state estimate is marked invalid for D s"},
    {FaultKind::kMpcFailure, "mpc-fail", ArgKind::kCount,
     "mpc-fail@T:N          the next N MPC solves from T fail"},
    {FaultKind::kPlannerFailure, "planner-fail", ArgKind::kCount,
     "planner-fail@T:N      the next N static-planner (B-spline) runs from T fail"},
    {FaultKind::kTracksLost, "tracks-lost", ArgKind::kDuration,
     "tracks-lost@T:D       no person reported for D s while they keep walking"},
    {FaultKind::kPersonStepsIn, "person-steps-in", ArgKind::kNone,
     "person-steps-in@T     a person appears 2.5 m ahead of the drone and walks at it"},
    {FaultKind::kDoorCloses, "door-closes", ArgKind::kNone,
     "door-closes@T         a panel closes across the planned route about 2 s ahead"},
    {FaultKind::kViewpointBlocked, "viewpoint-blocked", ArgKind::kIndex,
     "viewpoint-blocked@T:K a 0.6 m box stands on the K-th viewpoint of the flight order"},
};

const KindInfo* Find(FaultKind kind) {
  for (const KindInfo& k : kKinds) {
    if (k.kind == kind) return &k;
  }
  return nullptr;
}

// A finite number, the whole string.
bool ParseNumber(const std::string& s, double* out) {
  if (s.empty() || s.size() > 32) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

std::string Num(double v) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%.3f", v);
  std::string s = buffer;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// Faults longer than a day, or jumps beyond a kilometre, are typos.
constexpr double kMaxStartS = 1e6;
constexpr double kMaxDurationS = 86400.0;
constexpr double kMaxJumpM = 1000.0;
constexpr int kMaxCount = 1000000;

}  // namespace

const char* FaultKindName(FaultKind kind) {
  const KindInfo* k = Find(kind);
  return k != nullptr ? k->name : "unknown";
}

std::string FaultGrammar() {
  std::string s;
  for (const KindInfo& k : kKinds) {
    s += k.help;
    s += '\n';
  }
  return s;
}

Status ParseFaultSpec(const std::string& text, FaultSpec* spec) {
  const auto bad = [&](const std::string& why) {
    return Status::InvalidArgument("--fault '" + text + "': " + why +
                                   "; the form is KIND@T[:ARG], e.g. lidar-dropout@60:5 (see "
                                   "'vantage sim --help')");
  };
  const size_t at = text.find('@');
  if (at == std::string::npos) return bad("no '@T' start time");
  const std::string name = text.substr(0, at);
  const KindInfo* info = nullptr;
  for (const KindInfo& k : kKinds) {
    if (name == k.name) info = &k;
  }
  if (info == nullptr) {
    std::string names;
    for (const KindInfo& k : kKinds) names += std::string(names.empty() ? "" : ", ") + k.name;
    return bad("unknown kind '" + name + "' (known: " + names + ")");
  }
  const std::string rest = text.substr(at + 1);
  const size_t colon = rest.find(':');
  const std::string start = rest.substr(0, colon);
  const std::string arg = colon == std::string::npos ? std::string() : rest.substr(colon + 1);
  FaultSpec f;
  f.kind = info->kind;
  if (!ParseNumber(start, &f.start_s) || f.start_s < 0.0 || f.start_s > kMaxStartS) {
    return bad("the start time must be a number of seconds in [0, 1e6]");
  }
  const bool has_arg = colon != std::string::npos;
  double v = 0.0;
  switch (info->arg) {
    case ArgKind::kNone:
      if (has_arg) return bad(std::string(info->name) + " takes no ':ARG'");
      break;
    case ArgKind::kDuration:
      if (!has_arg || !ParseNumber(arg, &v) || v <= 0.0 || v > kMaxDurationS) {
        return bad("the duration after ':' must be a number of seconds in (0, 86400]");
      }
      f.duration_s = v;
      break;
    case ArgKind::kDistance:
      if (!has_arg || !ParseNumber(arg, &v) || v <= 0.0 || v > kMaxJumpM) {
        return bad("the jump after ':' must be a distance in metres in (0, 1000]");
      }
      f.magnitude_m = v;
      break;
    case ArgKind::kCount:
    case ArgKind::kIndex: {
      const double lo = info->arg == ArgKind::kCount ? 1.0 : 0.0;
      if (!has_arg || !ParseNumber(arg, &v) || v != std::floor(v) || v < lo || v > kMaxCount) {
        return bad(std::string("the ") + (info->arg == ArgKind::kCount ? "count" : "index") +
                   " after ':' must be a whole number in [" + Num(lo) + ", 1000000]");
      }
      f.count = static_cast<int>(v);
      break;
    }
  }
  f.text = FaultSpecToString(f);
  *spec = f;
  return Status::Ok();
}

std::string FaultSpecToString(const FaultSpec& spec) {
  const KindInfo* info = Find(spec.kind);
  if (info == nullptr) return "unknown";
  std::string s = std::string(info->name) + "@" + Num(spec.start_s);
  switch (info->arg) {
    case ArgKind::kNone:
      break;
    case ArgKind::kDuration:
      s += ":" + Num(spec.duration_s);
      break;
    case ArgKind::kDistance:
      s += ":" + Num(spec.magnitude_m);
      break;
    case ArgKind::kCount:
    case ArgKind::kIndex:
      s += ":" + std::to_string(spec.count);
      break;
  }
  return s;
}

}  // namespace vantage
