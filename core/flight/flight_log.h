#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/typed_id.h"
#include "core/flight/vehicle_interface.h"

namespace vantage {

constexpr const char* kFlightLogFormat = "vantage.flight_log";
constexpr int kFlightLogVersion = 1;

/// Kinds of flight-log events (the `event` field of an "event" record).
enum class FlightEventType {
  kPhase,             ///< The executor entered a new phase (detail: its name).
  kReplan,            ///< A new reference trajectory was planned (detail: why).
  kPlanFailed,        ///< The static planner gave no usable trajectory (detail: status).
  kBlocked,           ///< A viewpoint was found blocked (detail: reason).
  kRelocated,         ///< A blocked viewpoint was moved to a free pose (detail: offset).
  kViewAngleAdapted,  ///< The capture yaw was changed by the view-angle planner.
  kSkipped,           ///< A viewpoint was given up (detail: reason).
  kReached,           ///< The vehicle is at the viewpoint (position and yaw).
  kCaptured,          ///< The hold for capture at a viewpoint finished.
  kFallback,          ///< A setpoint was replaced by braking or hover (detail: why).
  kSensorDropout,     ///< A state or LiDAR stream went silent (detail: which).
  kSensorRecovered,   ///< It came back.
  kGeofence,          ///< A goal or setpoint was outside the geofence.
  kMissionDone,       ///< The mission finished (detail: how).
  kGiveWay,           ///< Giving way to a person, or resuming after it (detail: which, where).
};

/// The snake_case name used in the log, e.g. "view_angle_adapted".
const char* FlightEventTypeName(FlightEventType type);

/// A key and an already formatted JSON value (number, string with quotes, array, null).
struct FlightLogField {
  std::string key;
  std::string json_value;
};

/// Writes the flight log as JSON lines (docs/flight-executor.md): one object per line, keys in
/// a fixed order, numbers with fixed decimals (positions 1e-4 m, angles 1e-5 rad, times 1e-3 s),
/// -0 printed as 0 and non-finite values as null. No wall-clock timestamps. Wall-time
/// measurements go only into "timing" records (and the "timings" field of the summary), so
/// `grep -v '"type":"timing"'` of two runs of the same input compares equal.
/// The writer never throws; the stream's state tells whether writing failed.
class FlightLogWriter {
 public:
  /// `out` must outlive the writer. Nothing is written until the first call.
  explicit FlightLogWriter(std::ostream* out);

  /// First record: format, version and the caller's fields (mission name, hashes, rates).
  void WriteHeader(const std::vector<FlightLogField>& fields);
  /// Vehicle state as received.
  void WriteState(const VehicleState& state);
  /// A setpoint as sent; `source` says who made it ("mpc", "mpc_brake", "people_guard",
  /// "evasion_brake", "brake", "hover", "land", ...).
  void WriteSetpoint(const FlightSetpoint& setpoint, const char* source);
  /// Pose of the camera at one frame: position, yaw, fixed pitch, the viewpoint being
  /// captured (invalid between viewpoints) and whether this frame is part of a capture hold.
  void WriteCamera(double t_s, const Eigen::Vector3d& p_W, double yaw_rad, double pitch_rad,
                   ViewpointId viewpoint, bool capturing);
  void WriteEvent(double t_s, FlightEventType type, ViewpointId viewpoint,
                  const std::string& detail);
  /// A wall-time measurement of one call ("mpc", "bspline", "view_angle", "map_insert").
  void WriteTiming(double t_s, const char* what, double ms);
  /// Any other record: {"type":type,"t":t_s, fields...}.
  void WriteRecord(const std::string& type, double t_s, const std::vector<FlightLogField>& fields);

  int64_t records_written() const { return records_; }

  /// JSON value formatting helpers (used by callers to build fields).
  static std::string Number(double value, int decimals);
  static std::string Integer(int64_t value);
  static std::string String(const std::string& value);
  static std::string Bool(bool value);
  static std::string Vector(const Eigen::Vector3d& v, int decimals);

 private:
  void Line(const std::string& body);

  std::ostream* out_;
  int64_t records_ = 0;
};

}  // namespace vantage
