#include "core/flight/flight_log.h"

#include <cmath>
#include <cstdio>

namespace vantage {
namespace {

constexpr int kLengthDecimals = 4;
constexpr int kAngleDecimals = 5;
constexpr int kTimeDecimals = 3;

}  // namespace

const char* FlightEventTypeName(FlightEventType type) {
  switch (type) {
    case FlightEventType::kPhase:
      return "phase";
    case FlightEventType::kReplan:
      return "replan";
    case FlightEventType::kPlanFailed:
      return "plan_failed";
    case FlightEventType::kBlocked:
      return "blocked";
    case FlightEventType::kRelocated:
      return "relocated";
    case FlightEventType::kViewAngleAdapted:
      return "view_angle_adapted";
    case FlightEventType::kSkipped:
      return "skipped";
    case FlightEventType::kReached:
      return "reached";
    case FlightEventType::kCaptured:
      return "captured";
    case FlightEventType::kFallback:
      return "fallback";
    case FlightEventType::kSensorDropout:
      return "sensor_dropout";
    case FlightEventType::kSensorRecovered:
      return "sensor_recovered";
    case FlightEventType::kGeofence:
      return "geofence";
    case FlightEventType::kMissionDone:
      return "mission_done";
    case FlightEventType::kGiveWay:
      return "give_way";
  }
  return "unknown";
}

FlightLogWriter::FlightLogWriter(std::ostream* out) : out_(out) {}

std::string FlightLogWriter::Number(double value, int decimals) {
  if (!std::isfinite(value)) return "null";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string s(buffer);
  // "-0.000" and "0.000" must print the same, so that sign noise never shows in a diff.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string FlightLogWriter::Integer(int64_t value) { return std::to_string(value); }

std::string FlightLogWriter::String(const std::string& value) {
  std::string s = "\"";
  for (const char c : value) {
    switch (c) {
      case '"':
        s += "\\\"";
        break;
      case '\\':
        s += "\\\\";
        break;
      case '\n':
        s += "\\n";
        break;
      case '\t':
        s += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", static_cast<unsigned char>(c));
          s += buffer;
        } else {
          s += c;
        }
    }
  }
  s += "\"";
  return s;
}

std::string FlightLogWriter::Bool(bool value) { return value ? "true" : "false"; }

std::string FlightLogWriter::Vector(const Eigen::Vector3d& v, int decimals) {
  return "[" + Number(v.x(), decimals) + "," + Number(v.y(), decimals) + "," +
         Number(v.z(), decimals) + "]";
}

void FlightLogWriter::Line(const std::string& body) {
  if (out_ == nullptr) return;
  (*out_) << body << '\n';
  ++records_;
}

void FlightLogWriter::WriteHeader(const std::vector<FlightLogField>& fields) {
  std::string s = "{\"type\":\"header\",\"format\":" + String(kFlightLogFormat) +
                  ",\"version\":" + Integer(kFlightLogVersion);
  for (const FlightLogField& f : fields) s += "," + String(f.key) + ":" + f.json_value;
  Line(s + "}");
}

void FlightLogWriter::WriteState(const VehicleState& state) {
  Line("{\"type\":\"state\",\"t\":" + Number(state.t_s, kTimeDecimals) + ",\"p\":" +
       Vector(state.p_W, kLengthDecimals) + ",\"v\":" + Vector(state.v_W, kLengthDecimals) +
       ",\"yaw\":" + Number(state.yaw_rad, kAngleDecimals) + ",\"valid\":" + Bool(state.valid) +
       "}");
}

void FlightLogWriter::WriteSetpoint(const FlightSetpoint& setpoint, const char* source) {
  Line("{\"type\":\"setpoint\",\"t\":" + Number(setpoint.t_s, kTimeDecimals) + ",\"p\":" +
       Vector(setpoint.p_W, kLengthDecimals) + ",\"v\":" + Vector(setpoint.v_W, kLengthDecimals) +
       ",\"a\":" + Vector(setpoint.a_W, kLengthDecimals) +
       ",\"yaw\":" + Number(setpoint.yaw_rad, kAngleDecimals) + ",\"yaw_rate\":" +
       Number(setpoint.yaw_rate_radps, kAngleDecimals) + ",\"source\":" + String(source) + "}");
}

void FlightLogWriter::WriteCamera(double t_s, const Eigen::Vector3d& p_W, double yaw_rad,
                                  double pitch_rad, ViewpointId viewpoint, bool capturing) {
  Line("{\"type\":\"camera\",\"t\":" + Number(t_s, kTimeDecimals) +
       ",\"p\":" + Vector(p_W, kLengthDecimals) + ",\"yaw\":" + Number(yaw_rad, kAngleDecimals) +
       ",\"pitch\":" + Number(pitch_rad, kAngleDecimals) +
       ",\"viewpoint\":" + Integer(viewpoint.value()) + ",\"capturing\":" + Bool(capturing) + "}");
}

void FlightLogWriter::WriteEvent(double t_s, FlightEventType type, ViewpointId viewpoint,
                                 const std::string& detail) {
  Line("{\"type\":\"event\",\"t\":" + Number(t_s, kTimeDecimals) +
       ",\"event\":" + String(FlightEventTypeName(type)) +
       ",\"viewpoint\":" + Integer(viewpoint.value()) + ",\"detail\":" + String(detail) + "}");
}

void FlightLogWriter::WriteTiming(double t_s, const char* what, double ms) {
  Line("{\"type\":\"timing\",\"t\":" + Number(t_s, kTimeDecimals) + ",\"what\":" + String(what) +
       ",\"ms\":" + Number(ms, 3) + "}");
}

void FlightLogWriter::WriteRecord(const std::string& type, double t_s,
                                  const std::vector<FlightLogField>& fields) {
  std::string s = "{\"type\":" + String(type) + ",\"t\":" + Number(t_s, kTimeDecimals);
  for (const FlightLogField& f : fields) s += "," + String(f.key) + ":" + f.json_value;
  Line(s + "}");
}

}  // namespace vantage
