#pragma once

// MAVLink v2 for the messages vantage-fly exchanges with an autopilot (docs/onboard.md): the
// frame codec (CRC-16/MCRF4XX with CRC_EXTRA, trailing-zero trimming and zero extension), a
// stream parser that survives garbage, split and concatenated datagrams, and the seven
// messages' payloads. Frames are NED as MAVLink defines them; the ENU conversion is the
// vehicle adapter's (runtime/mavlink_vehicle.h). std only.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vantage::mavlink {

constexpr uint8_t kStxV2 = 0xFD;
constexpr uint8_t kStxV1 = 0xFE;
/// INCOMPAT_FLAGS bit: the frame carries a 13-byte signature. Any other bit is unknown.
constexpr uint8_t kIncompatSigned = 0x01;
constexpr size_t kHeaderBytes = 10;     ///< STX through MSGID.
constexpr size_t kChecksumBytes = 2;    ///< CRC-16, little-endian.
constexpr size_t kSignatureBytes = 13;  ///< Only when signed.
constexpr size_t kMaxFrameBytes = kHeaderBytes + 255 + kChecksumBytes + kSignatureBytes;

/// CRC-16/MCRF4XX (reflected 0x8408, init 0xFFFF, no final xor), one byte at a time.
uint16_t CrcAccumulate(uint8_t byte, uint16_t crc);
/// The CRC of `size` bytes starting from `crc` (0xFFFF for a fresh checksum).
uint16_t Crc16(const uint8_t* data, size_t size, uint16_t crc = 0xFFFF);

/// Static facts of one message of the set Vantage knows.
struct MessageInfo {
  uint32_t id = 0;
  uint8_t crc_extra = 0;
  /// Payload bytes without extension fields (what CRC_EXTRA was computed over).
  uint8_t base_length = 0;
  /// Payload bytes with the extension fields Vantage decodes.
  uint8_t full_length = 0;
  const char* name = "";
};

/// The message's facts, or nullptr for a message id outside Vantage's set.
const MessageInfo* FindMessage(uint32_t message_id);

/// One frame as received (v2 only; v1 frames are skipped by the parser).
struct Frame {
  uint8_t incompat_flags = 0;
  uint8_t compat_flags = 0;
  uint8_t sequence = 0;
  uint8_t system_id = 0;
  uint8_t component_id = 0;
  uint32_t message_id = 0;
  /// The payload as sent (trailing zeros may be trimmed).
  std::vector<uint8_t> payload;
  /// True when the message is in Vantage's set and its checksum was verified. Frames of other
  /// messages are passed through unverified (their CRC_EXTRA is unknown) so that the telemetry
  /// log can record them; their contents are never decoded.
  bool verified = false;
  /// The whole frame's bytes, STX to checksum (and signature), for the telemetry log.
  std::vector<uint8_t> raw;
};

/// Encodes one v2 frame: trims the payload's trailing zeros (keeping at least one byte) and
/// appends the checksum with the message's CRC_EXTRA. `message_id` must be in Vantage's set
/// (std::invalid_argument otherwise); `payload` must not exceed 255 bytes.
std::vector<uint8_t> EncodeFrame(uint32_t message_id, const std::vector<uint8_t>& payload,
                                 uint8_t sequence, uint8_t system_id, uint8_t component_id);

/// What the parser threw away, for the log and the tests.
struct ParserStats {
  uint64_t frames = 0;            ///< Frames handed out (verified or passed through).
  uint64_t garbage_bytes = 0;     ///< Bytes skipped while looking for a frame start.
  uint64_t bad_checksum = 0;      ///< Known messages whose CRC did not match (resynced).
  uint64_t unknown_incompat = 0;  ///< Frames with unknown INCOMPAT_FLAGS bits (dropped).
  uint64_t v1_frames = 0;         ///< MAVLink v1 frames (skipped).
  uint64_t unknown_messages = 0;  ///< Frames of messages outside the set (passed through).
};

/// Stream parser. Push bytes as they arrive (whole or split UDP datagrams, a serial stream);
/// Next() hands out complete frames in order. Memory is bounded by one pending frame.
///
/// Resynchronisation: a known message with a bad checksum is taken as a false start, so the
/// search resumes at the byte after its STX; a frame of an unknown message is skipped whole,
/// as the reference C library does. v1 frames are skipped whole.
class FrameParser {
 public:
  void Push(const uint8_t* data, size_t size);
  /// The next complete frame, if any.
  bool Next(Frame* frame);
  const ParserStats& stats() const { return stats_; }

 private:
  std::vector<uint8_t> buffer_;
  size_t read_ = 0;
  ParserStats stats_;
};

// ---- Messages. Field names and units are MAVLink's (NED, metres, radians, m/s). ----

/// HEARTBEAT (0).
struct Heartbeat {
  static constexpr uint32_t kId = 0;
  uint32_t custom_mode = 0;
  uint8_t type = 0;
  uint8_t autopilot = 0;
  uint8_t base_mode = 0;
  uint8_t system_status = 0;
  uint8_t mavlink_version = 3;
};

/// LOCAL_POSITION_NED (32).
struct LocalPositionNed {
  static constexpr uint32_t kId = 32;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;
  float vx = 0, vy = 0, vz = 0;
};

/// COMMAND_LONG (76).
struct CommandLong {
  static constexpr uint32_t kId = 76;
  std::array<float, 7> param{};  ///< param1..param7.
  uint16_t command = 0;
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  uint8_t confirmation = 0;
};

/// COMMAND_ACK (77), with its extension fields.
struct CommandAck {
  static constexpr uint32_t kId = 77;
  uint16_t command = 0;
  uint8_t result = 0;  ///< MAV_RESULT: 0 accepted.
  uint8_t progress = 0;
  int32_t result_param2 = 0;
  uint8_t target_system = 0;
  uint8_t target_component = 0;
};

/// SET_POSITION_TARGET_LOCAL_NED (84).
struct SetPositionTargetLocalNed {
  static constexpr uint32_t kId = 84;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;
  float vx = 0, vy = 0, vz = 0;
  float afx = 0, afy = 0, afz = 0;
  float yaw = 0, yaw_rate = 0;
  uint16_t type_mask = 0;  ///< A set bit means "ignore" (see the constants below).
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  uint8_t coordinate_frame = 0;
};

/// POSITION_TARGET_LOCAL_NED (85): the autopilot's echo of its active target.
struct PositionTargetLocalNed {
  static constexpr uint32_t kId = 85;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;
  float vx = 0, vy = 0, vz = 0;
  float afx = 0, afy = 0, afz = 0;
  float yaw = 0, yaw_rate = 0;
  uint16_t type_mask = 0;
  uint8_t coordinate_frame = 0;
};

/// ODOMETRY (331), with its extension fields.
struct Odometry {
  static constexpr uint32_t kId = 331;
  uint64_t time_usec = 0;
  float x = 0, y = 0, z = 0;
  std::array<float, 4> q{1, 0, 0, 0};  ///< w, x, y, z (body to frame_id).
  float vx = 0, vy = 0, vz = 0;
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 21> pose_covariance{};
  std::array<float, 21> velocity_covariance{};
  uint8_t frame_id = 0;
  uint8_t child_frame_id = 0;
  uint8_t reset_counter = 0;
  uint8_t estimator_type = 0;
  int8_t quality = 0;
};

/// STATUSTEXT (253), with its extension fields: a line for the operator's ground station.
/// A text longer than one message is sent as chunks that share a non-zero `id`
/// (StatusTextChunks) and is put together again by StatusTextAssembler.
struct StatusText {
  static constexpr uint32_t kId = 253;
  uint8_t severity = 6;         ///< MAV_SEVERITY (kMavSeverity*).
  std::array<char, 50> text{};  ///< Not null-terminated when all 50 bytes are used.
  uint16_t id = 0;              ///< 0: the whole text is in this message.
  uint8_t chunk_seq = 0;        ///< The chunk's index within `id`, from 0.
};

// Full-length payloads (EncodeFrame trims them).
std::vector<uint8_t> EncodePayload(const Heartbeat& m);
std::vector<uint8_t> EncodePayload(const LocalPositionNed& m);
std::vector<uint8_t> EncodePayload(const CommandLong& m);
std::vector<uint8_t> EncodePayload(const CommandAck& m);
std::vector<uint8_t> EncodePayload(const SetPositionTargetLocalNed& m);
std::vector<uint8_t> EncodePayload(const PositionTargetLocalNed& m);
std::vector<uint8_t> EncodePayload(const Odometry& m);
std::vector<uint8_t> EncodePayload(const StatusText& m);

// Decoders of a (possibly trimmed or longer) payload: zero-extended, extra bytes ignored.
void DecodePayload(const std::vector<uint8_t>& payload, Heartbeat* m);
void DecodePayload(const std::vector<uint8_t>& payload, LocalPositionNed* m);
void DecodePayload(const std::vector<uint8_t>& payload, CommandLong* m);
void DecodePayload(const std::vector<uint8_t>& payload, CommandAck* m);
void DecodePayload(const std::vector<uint8_t>& payload, SetPositionTargetLocalNed* m);
void DecodePayload(const std::vector<uint8_t>& payload, PositionTargetLocalNed* m);
void DecodePayload(const std::vector<uint8_t>& payload, Odometry* m);
void DecodePayload(const std::vector<uint8_t>& payload, StatusText* m);

/// The STATUSTEXT messages that carry `text` (at most kMaxStatusTextBytes; longer is cut): one
/// with id 0 when it fits in 50 bytes, else chunks of 50 bytes sharing `id`, the last one
/// null-terminated (an empty last chunk when the text fills the others). With `id` 0 a longer
/// text is cut to the one message's 50 bytes.
constexpr size_t kMaxStatusTextBytes = 250;
std::vector<StatusText> StatusTextChunks(uint8_t severity, const std::string& text, uint16_t id);

/// Puts chunked STATUSTEXTs together again (MAVLink's rules: a null byte ends the text; id 0
/// is a whole text). Chunks may come interleaved with other messages but not with another
/// text's chunks; a text whose chunks are lost is dropped when the next text begins, or when
/// it would exceed kMaxStatusTextBytes.
class StatusTextAssembler {
 public:
  /// Takes one message; true when it completed a text, which is then in `text` and
  /// `severity`.
  bool Add(const StatusText& message, std::string* text, uint8_t* severity);
  /// Texts dropped incomplete so far.
  int dropped() const { return dropped_; }

 private:
  bool pending_ = false;
  uint16_t id_ = 0;
  uint8_t next_chunk_ = 0;
  uint8_t severity_ = 0;
  std::string text_;
  int dropped_ = 0;
};

/// A whole frame carrying `message`.
template <class Message>
std::vector<uint8_t> EncodeMessage(const Message& message, uint8_t sequence, uint8_t system_id,
                                   uint8_t component_id) {
  return EncodeFrame(Message::kId, EncodePayload(message), sequence, system_id, component_id);
}

/// The frame's message when it is a verified `Message`, else nullopt.
template <class Message>
std::optional<Message> DecodeAs(const Frame& frame) {
  if (!frame.verified || frame.message_id != Message::kId) return std::nullopt;
  Message message;
  DecodePayload(frame.payload, &message);
  return message;
}

// ---- Constants from common.xml, minimal.xml and PX4 that vantage-fly uses. ----
constexpr uint8_t kMavSeverityWarning = 4;
constexpr uint8_t kMavSeverityNotice = 5;
constexpr uint8_t kMavSeverityInfo = 6;
constexpr uint8_t kMavTypeOnboardController = 18;
constexpr uint8_t kMavTypeGcs = 6;
constexpr uint8_t kMavAutopilotInvalid = 8;
constexpr uint8_t kMavAutopilotPx4 = 12;
constexpr uint8_t kMavCompIdAutopilot = 1;
constexpr uint8_t kMavCompIdOnboardComputer = 191;
constexpr uint8_t kMavModeFlagSafetyArmed = 128;
constexpr uint8_t kMavModeFlagCustomModeEnabled = 1;
constexpr uint8_t kMavStateStandby = 3;
constexpr uint8_t kMavStateActive = 4;
constexpr uint8_t kMavFrameLocalNed = 1;
constexpr uint8_t kMavFrameBodyNed = 8;
constexpr uint16_t kMavCmdNavLand = 21;
constexpr uint16_t kMavCmdDoSetMode = 176;
constexpr uint16_t kMavCmdComponentArmDisarm = 400;
constexpr uint16_t kMavCmdSetMessageInterval = 511;
constexpr uint8_t kMavResultAccepted = 0;
constexpr uint8_t kMavResultTemporarilyRejected = 1;
constexpr uint8_t kMavResultDenied = 2;
constexpr uint8_t kMavResultUnsupported = 3;
constexpr uint8_t kMavResultFailed = 4;
constexpr uint8_t kMavResultInProgress = 5;
/// type_mask: position, velocity and acceleration feed-forward and yaw (yaw rate ignored).
constexpr uint16_t kTypeMaskPositionVelocityAccelYaw = 0x0800;
/// type_mask: position and yaw only.
constexpr uint16_t kTypeMaskPositionYaw = 0x09F8;
/// PX4's custom_mode: main mode in bits 16..23, sub mode in bits 24..31.
constexpr uint8_t kPx4MainModePosition = 3;
constexpr uint8_t kPx4MainModeAutoLand = 4;  ///< AUTO main mode; sub mode 6 is LAND.
constexpr uint8_t kPx4MainModeOffboard = 6;
constexpr uint8_t kPx4SubModeAutoLand = 6;
inline uint8_t Px4MainMode(uint32_t custom_mode) {
  return static_cast<uint8_t>((custom_mode >> 16) & 0xFF);
}
inline uint8_t Px4SubMode(uint32_t custom_mode) {
  return static_cast<uint8_t>((custom_mode >> 24) & 0xFF);
}

}  // namespace vantage::mavlink
