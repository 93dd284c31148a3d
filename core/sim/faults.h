#pragma once

#include <string>
#include <vector>

#include "core/common/status.h"

namespace vantage {

/// What a simulated fault breaks (`vantage sim --fault`, docs/reliability.md). Each one is
/// injected by the simulator into what the onboard executor receives, or, for the two solver
/// faults, through MissionExecutor::InjectFailures; the executor is not told which fault it is.
enum class FaultKind {
  kLidarDropout,      ///< No scan, and so no person track, reaches the executor.
  kLidarNan,          ///< Every point of every scan is NaN.
  kLidarZeroRange,    ///< Every point of every scan lies at the sensor (range 0).
  kLidarWrongPose,    ///< Scans are registered with a pose 1 m and 30 degrees off.
  kOdometryJump,      ///< The position estimate jumps by `magnitude` metres (+x) and stays off.
  kStateInvalid,      ///< The state estimate is marked invalid.
  kMpcFailure,        ///< The next `count` MPC solves fail.
  kPlannerFailure,    ///< The next `count` static-planner (B-spline) runs fail.
  kTracksLost,        ///< Perception reports no person while the people keep walking.
  kPersonStepsIn,     ///< A person appears ahead of the drone and walks at it.
  kDoorCloses,        ///< A panel closes across the drone's planned route ahead of it.
  kViewpointBlocked,  ///< A box stands on a viewpoint (the `count`-th of the flight order).
};

/// One fault. Grammar (repeatable `--fault`): `KIND@T[:ARG]`, T the simulated time [s] at which
/// it starts (>= 0), ARG a duration [s], a distance [m] or a count by kind (FaultGrammar()).
struct FaultSpec {
  FaultKind kind = FaultKind::kLidarDropout;
  /// Simulated time at which the fault starts [s].
  double start_s = 0.0;
  /// How long a timed fault lasts [s]; 0 for the others.
  double duration_s = 0.0;
  /// Jump distance of kOdometryJump [m].
  double magnitude_m = 0.0;
  /// Solves that fail (kMpcFailure, kPlannerFailure) or the flight-order index
  /// (kViewpointBlocked).
  int count = 0;
  /// The spec as given, normalised (FaultSpecToString).
  std::string text;

  /// Whether a timed fault is on at `t_s` (start_s <= t_s < start_s + duration_s).
  bool ActiveAt(double t_s) const { return t_s >= start_s && t_s < start_s + duration_s; }
};

/// Parses one `--fault` value. Invalid: a status naming what is wrong and the grammar's form.
Status ParseFaultSpec(const std::string& text, FaultSpec* spec);

/// The canonical form, e.g. "lidar-dropout@60:5" (numbers with up to 3 decimals).
std::string FaultSpecToString(const FaultSpec& spec);

/// "lidar-dropout", "odom-jump", ...: the KIND word of the grammar.
const char* FaultKindName(FaultKind kind);

/// The grammar, one line per kind, for `vantage sim --help` and the docs.
std::string FaultGrammar();

}  // namespace vantage
