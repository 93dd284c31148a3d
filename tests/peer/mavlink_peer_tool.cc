// Test-only bridge between Vantage's MAVLink v2 codec (formats/mavlink.h) and an independent
// peer, node-mavlink (tests/peer/mavlink_peer_test.js). Not installed, not used by vantage-fly.
//
//   mavlink_peer_tool encode
//     Writes the fixed frame set below to stdout, one frame a line: "<MESSAGE_NAME> <hex>",
//     lowercase hex of the whole frame (STX to checksum), in this order:
//      1. HEARTBEAT seq 0, 1/191: the reference vector (type 18, autopilot 8, status 4).
//      2. SET_POSITION_TARGET_LOCAL_NED seq 1, 1/191: the reference vector (x 1, y 2, z -1.5,
//         yaw 0.5, type_mask 0x09F8, target 1/1, frame 1, time 1000).
//      3. LOCAL_POSITION_NED seq 2, 1/1: the reference vector (time 2000, x 1, y 2, z -1.5,
//         vx 0.1; payload trimmed to 20 bytes).
//      4. HEARTBEAT seq 17, 1/1: PX4 (type 2, autopilot 12) armed in AUTO LAND
//         (custom_mode 0x06040000, base_mode 157, status 4).
//      5. LOCAL_POSITION_NED seq 200, 1/1: every field set (28 bytes).
//      6. COMMAND_LONG seq 3, 1/191: DO_SET_MODE 1, 6 (PX4 OFFBOARD) to 1/1; trimmed to 32.
//      7. COMMAND_LONG seq 4, 1/191: SET_MESSAGE_INTERVAL 331 every 20000 us, params 3..6
//         carrying test values (one not exact in float32), confirmation 3.
//      8. COMMAND_ACK seq 9, 1/1: DO_SET_MODE accepted, no extensions: trimmed to 1 byte.
//      9. COMMAND_ACK seq 10, 1/1: ARM_DISARM in progress with every extension set.
//     10. SET_POSITION_TARGET_LOCAL_NED seq 255, 1/191: position, velocity, acceleration and yaw
//         (type_mask 0x0800) in BODY_NED.
//     11. POSITION_TARGET_LOCAL_NED seq 33, 1/1: time_boot_ms above 2^31.
//     12. ODOMETRY seq 128, 1/1: time_usec above 2^53, covariances, every extension set
//         (quality -1): 233 bytes.
//     13. ODOMETRY seq 129, 1/1: velocity covariance unknown (NaN first), extensions zero:
//         trimmed to the 230 base bytes.
//     The values are spelled out in Frames() below; mavlink_peer_test.js holds the same values
//     as its oracle.
//
//   mavlink_peer_tool decode
//     Reads hex from stdin, one line at a time (blank lines skipped). Each line goes into a fresh
//     FrameParser; every frame it yields is printed as one JSON line:
//       {"line":L,"name":"...","msgid":N,"seq":N,"sysid":N,"compid":N,"len":N,
//        "incompat_flags":N,"compat_flags":N,"fields":{...}}
//     with MAVLink's field names; floats as %.9g (exact for float32), NaN and infinities as the
//     strings "NaN", "Infinity", "-Infinity", uint64 as a decimal string (JSON numbers lose
//     digits past 2^53), arrays (q, covariances) as JSON arrays. A line that is not all verified
//     frames of Vantage's set prints {"line":L,"error":"..."}.
//     Exit status: 0 when every line decoded whole, 1 when a line printed an error, 2 on bad
//     input (odd or non-hex digits) or usage.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "formats/mavlink.h"

namespace vantage::mavlink {
namespace {

struct NamedFrame {
  std::string name;
  std::vector<uint8_t> bytes;
};

template <class Message>
NamedFrame Make(const Message& message, uint8_t sequence, uint8_t system_id, uint8_t component_id) {
  return {FindMessage(Message::kId)->name,
          EncodeMessage(message, sequence, system_id, component_id)};
}

std::vector<NamedFrame> Frames() {
  std::vector<NamedFrame> frames;

  Heartbeat companion;  // 1
  companion.type = kMavTypeOnboardController;
  companion.autopilot = kMavAutopilotInvalid;
  companion.system_status = kMavStateActive;
  frames.push_back(Make(companion, 0, 1, kMavCompIdOnboardComputer));

  SetPositionTargetLocalNed hover;  // 2
  hover.time_boot_ms = 1000;
  hover.x = 1.0f;
  hover.y = 2.0f;
  hover.z = -1.5f;
  hover.yaw = 0.5f;
  hover.type_mask = kTypeMaskPositionYaw;
  hover.target_system = 1;
  hover.target_component = kMavCompIdAutopilot;
  hover.coordinate_frame = kMavFrameLocalNed;
  frames.push_back(Make(hover, 1, 1, kMavCompIdOnboardComputer));

  LocalPositionNed reference_position;  // 3
  reference_position.time_boot_ms = 2000;
  reference_position.x = 1.0f;
  reference_position.y = 2.0f;
  reference_position.z = -1.5f;
  reference_position.vx = 0.1f;
  frames.push_back(Make(reference_position, 2, 1, kMavCompIdAutopilot));

  Heartbeat px4;  // 4
  px4.custom_mode = (static_cast<uint32_t>(kPx4SubModeAutoLand) << 24) |
                    (static_cast<uint32_t>(kPx4MainModeAutoLand) << 16);
  px4.type = 2;  // MAV_TYPE_QUADROTOR.
  px4.autopilot = kMavAutopilotPx4;
  px4.base_mode = 157;  // Armed, stabilize, guided, auto, custom mode.
  px4.system_status = kMavStateActive;
  px4.mavlink_version = 3;
  frames.push_back(Make(px4, 17, 1, kMavCompIdAutopilot));

  LocalPositionNed position;  // 5
  position.time_boot_ms = 123456;
  position.x = 12.5f;
  position.y = -3.25f;
  position.z = -1.75f;
  position.vx = 0.5f;
  position.vy = -0.25f;
  position.vz = 0.125f;
  frames.push_back(Make(position, 200, 1, kMavCompIdAutopilot));

  CommandLong set_mode;  // 6
  set_mode.param = {1.0f, 6.0f, 0, 0, 0, 0, 0};
  set_mode.command = kMavCmdDoSetMode;
  set_mode.target_system = 1;
  set_mode.target_component = kMavCompIdAutopilot;
  frames.push_back(Make(set_mode, 3, 1, kMavCompIdOnboardComputer));

  CommandLong interval;  // 7
  interval.param = {331.0f, 20000.0f, -0.5f, 0.1f, 1000000.0f, -65536.0f, 1.0f};
  interval.command = kMavCmdSetMessageInterval;
  interval.target_system = 1;
  interval.target_component = kMavCompIdAutopilot;
  interval.confirmation = 3;
  frames.push_back(Make(interval, 4, 1, kMavCompIdOnboardComputer));

  CommandAck accepted;  // 8
  accepted.command = kMavCmdDoSetMode;
  accepted.result = kMavResultAccepted;
  frames.push_back(Make(accepted, 9, 1, kMavCompIdAutopilot));

  CommandAck in_progress;  // 9
  in_progress.command = kMavCmdComponentArmDisarm;
  in_progress.result = kMavResultInProgress;
  in_progress.progress = 42;
  in_progress.result_param2 = -123456789;
  in_progress.target_system = 1;
  in_progress.target_component = kMavCompIdOnboardComputer;
  frames.push_back(Make(in_progress, 10, 1, kMavCompIdAutopilot));

  SetPositionTargetLocalNed feedforward;  // 10
  feedforward.time_boot_ms = 987654;
  feedforward.x = 3.5f;
  feedforward.y = -2.25f;
  feedforward.z = -1.5f;
  feedforward.vx = 0.75f;
  feedforward.vy = -0.5f;
  feedforward.vz = 0.0625f;
  feedforward.afx = 0.125f;
  feedforward.afy = -0.375f;
  feedforward.afz = 0.25f;
  feedforward.yaw = 1.2345f;
  feedforward.type_mask = kTypeMaskPositionVelocityAccelYaw;
  feedforward.target_system = 1;
  feedforward.target_component = kMavCompIdAutopilot;
  feedforward.coordinate_frame = kMavFrameBodyNed;
  frames.push_back(Make(feedforward, 255, 1, kMavCompIdOnboardComputer));

  PositionTargetLocalNed echo;  // 11
  echo.time_boot_ms = 4000000000u;
  echo.x = -7.5f;
  echo.y = 8.25f;
  echo.z = -2.0f;
  echo.yaw = 3.14159274f;
  echo.yaw_rate = -0.75f;
  echo.type_mask = kTypeMaskPositionYaw;
  echo.coordinate_frame = kMavFrameLocalNed;
  frames.push_back(Make(echo, 33, 1, kMavCompIdAutopilot));

  Odometry vio;  // 12
  vio.time_usec = 0x1122334455667788ull;
  vio.x = 1.25f;
  vio.y = -2.5f;
  vio.z = -0.75f;
  vio.q = {0.5f, 0.5f, -0.5f, 0.5f};
  vio.vx = 0.25f;
  vio.vy = -0.125f;
  vio.vz = 0.0625f;
  vio.rollspeed = 0.01f;
  vio.pitchspeed = -0.02f;
  vio.yawspeed = 0.5f;
  for (int i = 0; i < 21; ++i) {
    // (i + 1) / 16 with alternating sign; (i - 10) / 4 (one zero in the middle). Exact.
    vio.pose_covariance[i] = static_cast<float>((i % 2 == 0 ? 1 : -1) * (i + 1)) / 16.0f;
    vio.velocity_covariance[i] = static_cast<float>(i - 10) / 4.0f;
  }
  vio.frame_id = 20;        // MAV_FRAME_LOCAL_FRD.
  vio.child_frame_id = 12;  // MAV_FRAME_BODY_FRD.
  vio.reset_counter = 7;
  vio.estimator_type = 3;  // MAV_ESTIMATOR_TYPE_VIO.
  vio.quality = -1;        // Failed.
  frames.push_back(Make(vio, 128, 1, kMavCompIdAutopilot));

  Odometry no_velocity;  // 13
  no_velocity.time_usec = 5000000;
  no_velocity.x = -0.5f;
  no_velocity.y = 0.25f;
  no_velocity.z = -3.0f;
  no_velocity.q = {1.0f, 0.0f, 0.0f, 0.0f};
  no_velocity.pose_covariance[0] = 0.01f;   // Row-major upper triangle: x variance,
  no_velocity.pose_covariance[6] = 0.01f;   // y variance,
  no_velocity.pose_covariance[11] = 0.04f;  // z variance,
  no_velocity.pose_covariance[20] = 0.5f;   // yaw variance.
  no_velocity.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();  // Unknown.
  no_velocity.frame_id = 20;
  no_velocity.child_frame_id = 12;
  frames.push_back(Make(no_velocity, 129, 1, kMavCompIdAutopilot));

  StatusText relocated;  // 14: a line in one message.
  relocated.severity = kMavSeverityInfo;
  const std::string relocated_text = "vantage: viewpoint 12 relocated: 0.42 m";
  std::copy(relocated_text.begin(), relocated_text.end(), relocated.text.begin());
  frames.push_back(Make(relocated, 40, 1, kMavCompIdOnboardComputer));

  // 15: the third chunk of a long line, all 50 bytes used (not null-terminated).
  const std::vector<StatusText> chunks = StatusTextChunks(
      kMavSeverityWarning,
      "vantage: viewpoint 7 skipped: no plan after 3 attempts: static planner: infeasible; "
      "vantage: viewpoint 7 skipped: no plan after 3 attempts: static planner: infeasible",
      513);
  frames.push_back(Make(chunks.at(2), 41, 1, kMavCompIdOnboardComputer));

  return frames;
}

std::string ToHex(const std::vector<uint8_t>& bytes) {
  static const char* kDigits = "0123456789abcdef";
  std::string hex;
  for (uint8_t b : bytes) {
    hex.push_back(kDigits[b >> 4]);
    hex.push_back(kDigits[b & 15]);
  }
  return hex;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool FromHex(const std::string& hex, std::vector<uint8_t>* bytes) {
  if (hex.size() % 2 != 0) return false;
  bytes->clear();
  for (size_t i = 0; i < hex.size(); i += 2) {
    const int high = HexDigit(hex[i]);
    const int low = HexDigit(hex[i + 1]);
    if (high < 0 || low < 0) return false;
    bytes->push_back(static_cast<uint8_t>(high * 16 + low));
  }
  return true;
}

std::string JsonFloat(float value) {
  if (std::isnan(value)) return "\"NaN\"";
  if (std::isinf(value)) return value > 0 ? "\"Infinity\"" : "\"-Infinity\"";
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", static_cast<double>(value));
  return text;
}

// One JSON object, written in order. Keys and string values are plain ASCII without quotes or
// backslashes (field and message names), so they need no escaping.
class JsonObject {
 public:
  JsonObject& Raw(const char* key, const std::string& json) {
    text_ += text_.size() > 1 ? "," : "";
    text_ += "\"";
    text_ += key;
    text_ += "\":";
    text_ += json;
    return *this;
  }
  JsonObject& Int(const char* key, int64_t value) { return Raw(key, std::to_string(value)); }
  JsonObject& String(const char* key, const std::string& value) {
    return Raw(key, "\"" + value + "\"");
  }
  JsonObject& Float(const char* key, float value) { return Raw(key, JsonFloat(value)); }
  template <size_t N>
  JsonObject& Floats(const char* key, const std::array<float, N>& values) {
    std::string json = "[";
    for (size_t i = 0; i < N; ++i) json += (i > 0 ? "," : "") + JsonFloat(values[i]);
    return Raw(key, json + "]");
  }
  std::string Close() const { return text_ + "}"; }

 private:
  std::string text_ = "{";
};

JsonObject Fields(const Heartbeat& m) {
  JsonObject o;
  o.Int("custom_mode", m.custom_mode)
      .Int("type", m.type)
      .Int("autopilot", m.autopilot)
      .Int("base_mode", m.base_mode)
      .Int("system_status", m.system_status)
      .Int("mavlink_version", m.mavlink_version);
  return o;
}

JsonObject Fields(const LocalPositionNed& m) {
  JsonObject o;
  o.Int("time_boot_ms", m.time_boot_ms)
      .Float("x", m.x)
      .Float("y", m.y)
      .Float("z", m.z)
      .Float("vx", m.vx)
      .Float("vy", m.vy)
      .Float("vz", m.vz);
  return o;
}

JsonObject Fields(const CommandLong& m) {
  static const char* kParams[] = {"param1", "param2", "param3", "param4",
                                  "param5", "param6", "param7"};
  JsonObject o;
  for (size_t i = 0; i < m.param.size(); ++i) o.Float(kParams[i], m.param[i]);
  o.Int("command", m.command)
      .Int("target_system", m.target_system)
      .Int("target_component", m.target_component)
      .Int("confirmation", m.confirmation);
  return o;
}

JsonObject Fields(const CommandAck& m) {
  JsonObject o;
  o.Int("command", m.command)
      .Int("result", m.result)
      .Int("progress", m.progress)
      .Int("result_param2", m.result_param2)
      .Int("target_system", m.target_system)
      .Int("target_component", m.target_component);
  return o;
}

JsonObject Fields(const SetPositionTargetLocalNed& m) {
  JsonObject o;
  o.Int("time_boot_ms", m.time_boot_ms)
      .Float("x", m.x)
      .Float("y", m.y)
      .Float("z", m.z)
      .Float("vx", m.vx)
      .Float("vy", m.vy)
      .Float("vz", m.vz)
      .Float("afx", m.afx)
      .Float("afy", m.afy)
      .Float("afz", m.afz)
      .Float("yaw", m.yaw)
      .Float("yaw_rate", m.yaw_rate)
      .Int("type_mask", m.type_mask)
      .Int("target_system", m.target_system)
      .Int("target_component", m.target_component)
      .Int("coordinate_frame", m.coordinate_frame);
  return o;
}

JsonObject Fields(const PositionTargetLocalNed& m) {
  JsonObject o;
  o.Int("time_boot_ms", m.time_boot_ms)
      .Float("x", m.x)
      .Float("y", m.y)
      .Float("z", m.z)
      .Float("vx", m.vx)
      .Float("vy", m.vy)
      .Float("vz", m.vz)
      .Float("afx", m.afx)
      .Float("afy", m.afy)
      .Float("afz", m.afz)
      .Float("yaw", m.yaw)
      .Float("yaw_rate", m.yaw_rate)
      .Int("type_mask", m.type_mask)
      .Int("coordinate_frame", m.coordinate_frame);
  return o;
}

JsonObject Fields(const Odometry& m) {
  JsonObject o;
  o.String("time_usec", std::to_string(m.time_usec))
      .Float("x", m.x)
      .Float("y", m.y)
      .Float("z", m.z)
      .Floats("q", m.q)
      .Float("vx", m.vx)
      .Float("vy", m.vy)
      .Float("vz", m.vz)
      .Float("rollspeed", m.rollspeed)
      .Float("pitchspeed", m.pitchspeed)
      .Float("yawspeed", m.yawspeed)
      .Floats("pose_covariance", m.pose_covariance)
      .Floats("velocity_covariance", m.velocity_covariance)
      .Int("frame_id", m.frame_id)
      .Int("child_frame_id", m.child_frame_id)
      .Int("reset_counter", m.reset_counter)
      .Int("estimator_type", m.estimator_type)
      .Int("quality", m.quality);
  return o;
}

JsonObject Fields(const StatusText& m) {
  JsonObject o;
  const auto end = std::find(m.text.begin(), m.text.end(), '\0');
  o.Int("severity", m.severity)
      .String("text", std::string(m.text.begin(), end))
      .Int("id", m.id)
      .Int("chunk_seq", m.chunk_seq);
  return o;
}

template <class Message>
bool TryFields(const Frame& frame, std::string* json) {
  const std::optional<Message> message = DecodeAs<Message>(frame);
  if (!message) return false;
  *json = Fields(*message).Close();
  return true;
}

// The decoded fields of a verified frame of Vantage's set, or "" for any other frame.
std::string FieldsJson(const Frame& frame) {
  std::string json;
  if (TryFields<Heartbeat>(frame, &json) || TryFields<LocalPositionNed>(frame, &json) ||
      TryFields<CommandLong>(frame, &json) || TryFields<CommandAck>(frame, &json) ||
      TryFields<SetPositionTargetLocalNed>(frame, &json) ||
      TryFields<PositionTargetLocalNed>(frame, &json) || TryFields<Odometry>(frame, &json) ||
      TryFields<StatusText>(frame, &json)) {
    return json;
  }
  return "";
}

void PrintError(int line, const std::string& why) {
  std::cout << JsonObject().Int("line", line).String("error", why).Close() << "\n";
}

int Encode() {
  for (const NamedFrame& frame : Frames()) {
    std::cout << frame.name << " " << ToHex(frame.bytes) << "\n";
  }
  return 0;
}

int Decode() {
  bool failed = false;
  std::string text;
  int line = 0;
  while (std::getline(std::cin, text)) {
    ++line;
    while (!text.empty() && (text.back() == '\r' || text.back() == ' ')) text.pop_back();
    if (text.empty()) continue;
    std::vector<uint8_t> bytes;
    if (!FromHex(text, &bytes)) {
      std::cerr << "mavlink_peer_tool: line " << line << " is not an even count of hex digits\n";
      return 2;
    }
    FrameParser parser;
    parser.Push(bytes.data(), bytes.size());
    Frame frame;
    size_t framed = 0;
    int frames = 0;
    while (parser.Next(&frame)) {
      framed += frame.raw.size();
      ++frames;
      const std::string fields = FieldsJson(frame);
      if (fields.empty()) {
        failed = true;
        PrintError(line, "message " + std::to_string(frame.message_id) +
                             " is outside Vantage's set (not verified, not decoded)");
        continue;
      }
      std::cout << JsonObject()
                       .Int("line", line)
                       .String("name", FindMessage(frame.message_id)->name)
                       .Int("msgid", frame.message_id)
                       .Int("seq", frame.sequence)
                       .Int("sysid", frame.system_id)
                       .Int("compid", frame.component_id)
                       .Int("len", static_cast<int64_t>(frame.payload.size()))
                       .Int("incompat_flags", frame.incompat_flags)
                       .Int("compat_flags", frame.compat_flags)
                       .Raw("fields", fields)
                       .Close()
                << "\n";
    }
    if (frames == 0 || framed != bytes.size()) {
      failed = true;
      const ParserStats& s = parser.stats();
      PrintError(line,
                 std::to_string(bytes.size() - framed) + " of " + std::to_string(bytes.size()) +
                     " bytes were not in a frame (bad_checksum " + std::to_string(s.bad_checksum) +
                     ", garbage " + std::to_string(s.garbage_bytes) + ", unknown_incompat " +
                     std::to_string(s.unknown_incompat) + ", v1 " + std::to_string(s.v1_frames) +
                     ")");
    }
  }
  return failed ? 1 : 0;
}

}  // namespace
}  // namespace vantage::mavlink

int main(int argc, char** argv) {
  const std::string mode = argc == 2 ? argv[1] : "";
  if (mode == "encode") return vantage::mavlink::Encode();
  if (mode == "decode") return vantage::mavlink::Decode();
  std::cerr << "usage: mavlink_peer_tool encode|decode (see tests/peer/mavlink_peer_tool.cc)\n";
  return 2;
}
