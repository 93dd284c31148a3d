#include "formats/mavlink.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace vantage::mavlink {
namespace {

// Vantage's message set. CRC_EXTRA values and lengths from common.xml / minimal.xml (see
// ../shared/reference/mavlink.md).
constexpr MessageInfo kMessages[] = {
    {Heartbeat::kId, 50, 9, 9, "HEARTBEAT"},
    {LocalPositionNed::kId, 185, 28, 28, "LOCAL_POSITION_NED"},
    {CommandLong::kId, 152, 33, 33, "COMMAND_LONG"},
    {CommandAck::kId, 143, 3, 10, "COMMAND_ACK"},
    {SetPositionTargetLocalNed::kId, 143, 53, 53, "SET_POSITION_TARGET_LOCAL_NED"},
    {PositionTargetLocalNed::kId, 140, 51, 51, "POSITION_TARGET_LOCAL_NED"},
    {Odometry::kId, 91, 230, 233, "ODOMETRY"},
    {StatusText::kId, 83, 51, 54, "STATUSTEXT"},
};

// Little-endian field writer over a full-length payload.
class Writer {
 public:
  explicit Writer(size_t size) : bytes_(size, 0) {}
  template <class T>
  void Put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    // The wire is little-endian, as is every host Vantage builds for (checked below).
    std::memcpy(bytes_.data() + offset_, &value, sizeof(T));
    offset_ += sizeof(T);
  }
  template <class T, size_t N>
  void PutArray(const std::array<T, N>& values) {
    for (const T& v : values) Put(v);
  }
  std::vector<uint8_t> Take() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
  size_t offset_ = 0;
};

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the MAVLink codec assumes a little-endian host");

// Little-endian reader over a payload zero-extended to `size` bytes.
class Reader {
 public:
  Reader(const std::vector<uint8_t>& payload, size_t size) : bytes_(size, 0) {
    // An empty payload (LEN 0, which node-mavlink sends for all-zero messages) has no data()
    // to copy from.
    if (!payload.empty()) {
      std::memcpy(bytes_.data(), payload.data(), std::min(size, payload.size()));
    }
  }
  template <class T>
  T Get() {
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  template <class T, size_t N>
  void GetArray(std::array<T, N>* values) {
    for (T& v : *values) v = Get<T>();
  }

 private:
  std::vector<uint8_t> bytes_;
  size_t offset_ = 0;
};

size_t FullLength(uint32_t id) { return FindMessage(id)->full_length; }

}  // namespace

uint16_t CrcAccumulate(uint8_t byte, uint16_t crc) {
  uint8_t tmp = static_cast<uint8_t>(byte ^ (crc & 0xFF));
  tmp = static_cast<uint8_t>(tmp ^ (tmp << 4));
  return static_cast<uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

uint16_t Crc16(const uint8_t* data, size_t size, uint16_t crc) {
  for (size_t i = 0; i < size; ++i) crc = CrcAccumulate(data[i], crc);
  return crc;
}

const MessageInfo* FindMessage(uint32_t message_id) {
  for (const MessageInfo& info : kMessages) {
    if (info.id == message_id) return &info;
  }
  return nullptr;
}

std::vector<uint8_t> EncodeFrame(uint32_t message_id, const std::vector<uint8_t>& payload,
                                 uint8_t sequence, uint8_t system_id, uint8_t component_id) {
  const MessageInfo* info = FindMessage(message_id);
  if (info == nullptr) {
    throw std::invalid_argument("mavlink: no CRC_EXTRA known for message " +
                                std::to_string(message_id));
  }
  if (payload.size() > 255) throw std::invalid_argument("mavlink: payload over 255 bytes");
  size_t length = payload.size();
  while (length > 1 && payload[length - 1] == 0) --length;
  if (length == 0) length = 1;  // An empty payload goes out as one zero byte.
  std::vector<uint8_t> frame;
  frame.reserve(kHeaderBytes + length + kChecksumBytes);
  frame.push_back(kStxV2);
  frame.push_back(static_cast<uint8_t>(length));
  frame.push_back(0);  // INCOMPAT_FLAGS: unsigned.
  frame.push_back(0);  // COMPAT_FLAGS.
  frame.push_back(sequence);
  frame.push_back(system_id);
  frame.push_back(component_id);
  frame.push_back(static_cast<uint8_t>(message_id & 0xFF));
  frame.push_back(static_cast<uint8_t>((message_id >> 8) & 0xFF));
  frame.push_back(static_cast<uint8_t>((message_id >> 16) & 0xFF));
  for (size_t i = 0; i < length; ++i) frame.push_back(i < payload.size() ? payload[i] : 0);
  uint16_t crc = Crc16(frame.data() + 1, frame.size() - 1);
  crc = CrcAccumulate(info->crc_extra, crc);
  frame.push_back(static_cast<uint8_t>(crc & 0xFF));
  frame.push_back(static_cast<uint8_t>(crc >> 8));
  return frame;
}

void FrameParser::Push(const uint8_t* data, size_t size) {
  // Compact what has been consumed before growing, so the buffer stays about one frame long.
  if (read_ > 0) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(read_));
    read_ = 0;
  }
  buffer_.insert(buffer_.end(), data, data + size);
}

bool FrameParser::Next(Frame* frame) {
  while (read_ < buffer_.size()) {
    const uint8_t stx = buffer_[read_];
    if (stx != kStxV2 && stx != kStxV1) {
      ++stats_.garbage_bytes;
      ++read_;
      continue;
    }
    const size_t available = buffer_.size() - read_;
    const uint8_t* p = buffer_.data() + read_;
    if (stx == kStxV1) {
      // v1: STX LEN SEQ SYS COMP MSGID PAYLOAD CRC. Skipped whole.
      if (available < 2) return false;
      const size_t total = 6 + static_cast<size_t>(p[1]) + kChecksumBytes;
      if (available < total) return false;
      ++stats_.v1_frames;
      read_ += total;
      continue;
    }
    if (available < kHeaderBytes) return false;
    const uint8_t length = p[1];
    const uint8_t incompat = p[2];
    if ((incompat & ~kIncompatSigned) != 0) {
      // Unknown incompatibility bits: the frame cannot be understood; its length may not even
      // mean what we think, so resume at the next byte.
      ++stats_.unknown_incompat;
      ++read_;
      continue;
    }
    const size_t total = kHeaderBytes + length + kChecksumBytes +
                         ((incompat & kIncompatSigned) != 0 ? kSignatureBytes : 0);
    if (available < total) return false;
    const uint32_t id = static_cast<uint32_t>(p[7]) | (static_cast<uint32_t>(p[8]) << 8) |
                        (static_cast<uint32_t>(p[9]) << 16);
    const MessageInfo* info = FindMessage(id);
    bool verified = false;
    if (info != nullptr) {
      uint16_t crc = Crc16(p + 1, kHeaderBytes - 1 + length);
      crc = CrcAccumulate(info->crc_extra, crc);
      const uint16_t sent = static_cast<uint16_t>(p[kHeaderBytes + length]) |
                            static_cast<uint16_t>(p[kHeaderBytes + length + 1] << 8);
      if (crc != sent) {
        ++stats_.bad_checksum;
        ++read_;  // A false start, or a damaged frame: look for the next STX inside it.
        continue;
      }
      verified = true;
    } else {
      ++stats_.unknown_messages;
    }
    frame->incompat_flags = incompat;
    frame->compat_flags = p[3];
    frame->sequence = p[4];
    frame->system_id = p[5];
    frame->component_id = p[6];
    frame->message_id = id;
    frame->payload.assign(p + kHeaderBytes, p + kHeaderBytes + length);
    frame->verified = verified;
    frame->raw.assign(p, p + total);
    read_ += total;
    ++stats_.frames;
    return true;
  }
  return false;
}

// ---- Payloads, fields in wire order (largest type first; extensions last). ----

std::vector<uint8_t> EncodePayload(const Heartbeat& m) {
  Writer w(FullLength(Heartbeat::kId));
  w.Put(m.custom_mode);
  w.Put(m.type);
  w.Put(m.autopilot);
  w.Put(m.base_mode);
  w.Put(m.system_status);
  w.Put(m.mavlink_version);
  return w.Take();
}

void DecodePayload(const std::vector<uint8_t>& payload, Heartbeat* m) {
  Reader r(payload, FullLength(Heartbeat::kId));
  m->custom_mode = r.Get<uint32_t>();
  m->type = r.Get<uint8_t>();
  m->autopilot = r.Get<uint8_t>();
  m->base_mode = r.Get<uint8_t>();
  m->system_status = r.Get<uint8_t>();
  m->mavlink_version = r.Get<uint8_t>();
}

std::vector<uint8_t> EncodePayload(const LocalPositionNed& m) {
  Writer w(FullLength(LocalPositionNed::kId));
  w.Put(m.time_boot_ms);
  for (float f : {m.x, m.y, m.z, m.vx, m.vy, m.vz}) w.Put(f);
  return w.Take();
}

void DecodePayload(const std::vector<uint8_t>& payload, LocalPositionNed* m) {
  Reader r(payload, FullLength(LocalPositionNed::kId));
  m->time_boot_ms = r.Get<uint32_t>();
  for (float* f : {&m->x, &m->y, &m->z, &m->vx, &m->vy, &m->vz}) *f = r.Get<float>();
}

std::vector<uint8_t> EncodePayload(const CommandLong& m) {
  Writer w(FullLength(CommandLong::kId));
  w.PutArray(m.param);
  w.Put(m.command);
  w.Put(m.target_system);
  w.Put(m.target_component);
  w.Put(m.confirmation);
  return w.Take();
}

void DecodePayload(const std::vector<uint8_t>& payload, CommandLong* m) {
  Reader r(payload, FullLength(CommandLong::kId));
  r.GetArray(&m->param);
  m->command = r.Get<uint16_t>();
  m->target_system = r.Get<uint8_t>();
  m->target_component = r.Get<uint8_t>();
  m->confirmation = r.Get<uint8_t>();
}

std::vector<uint8_t> EncodePayload(const CommandAck& m) {
  Writer w(FullLength(CommandAck::kId));
  w.Put(m.command);
  w.Put(m.result);
  w.Put(m.progress);
  w.Put(m.result_param2);
  w.Put(m.target_system);
  w.Put(m.target_component);
  return w.Take();
}

void DecodePayload(const std::vector<uint8_t>& payload, CommandAck* m) {
  Reader r(payload, FullLength(CommandAck::kId));
  m->command = r.Get<uint16_t>();
  m->result = r.Get<uint8_t>();
  m->progress = r.Get<uint8_t>();
  m->result_param2 = r.Get<int32_t>();
  m->target_system = r.Get<uint8_t>();
  m->target_component = r.Get<uint8_t>();
}

// SET_POSITION_TARGET_LOCAL_NED and POSITION_TARGET_LOCAL_NED share their first twelve
// fields in wire order: time, position, velocity, acceleration, yaw, yaw rate, type mask.
template <class Target>
void PutTargetFields(const Target& m, Writer* w) {
  w->Put(m.time_boot_ms);
  for (float f : {m.x, m.y, m.z, m.vx, m.vy, m.vz, m.afx, m.afy, m.afz, m.yaw, m.yaw_rate}) {
    w->Put(f);
  }
  w->Put(m.type_mask);
}

template <class Target>
void GetTargetFields(Reader* r, Target* m) {
  m->time_boot_ms = r->Get<uint32_t>();
  for (float* f : {&m->x, &m->y, &m->z, &m->vx, &m->vy, &m->vz, &m->afx, &m->afy, &m->afz, &m->yaw,
                   &m->yaw_rate}) {
    *f = r->Get<float>();
  }
  m->type_mask = r->Get<uint16_t>();
}

std::vector<uint8_t> EncodePayload(const SetPositionTargetLocalNed& m) {
  Writer w(FullLength(SetPositionTargetLocalNed::kId));
  PutTargetFields(m, &w);
  w.Put(m.target_system);
  w.Put(m.target_component);
  w.Put(m.coordinate_frame);
  return w.Take();
}

void DecodePayload(const std::vector<uint8_t>& payload, SetPositionTargetLocalNed* m) {
  Reader r(payload, FullLength(SetPositionTargetLocalNed::kId));
  GetTargetFields(&r, m);
  m->target_system = r.Get<uint8_t>();
  m->target_component = r.Get<uint8_t>();
  m->coordinate_frame = r.Get<uint8_t>();
}

std::vector<uint8_t> EncodePayload(const PositionTargetLocalNed& m) {
  Writer w(FullLength(PositionTargetLocalNed::kId));
  PutTargetFields(m, &w);
  w.Put(m.coordinate_frame);
  return w.Take();
}

void DecodePayload(const std::vector<uint8_t>& payload, PositionTargetLocalNed* m) {
  Reader r(payload, FullLength(PositionTargetLocalNed::kId));
  GetTargetFields(&r, m);
  m->coordinate_frame = r.Get<uint8_t>();
}

std::vector<uint8_t> EncodePayload(const Odometry& m) {
  Writer w(FullLength(Odometry::kId));
  w.Put(m.time_usec);
  for (float f : {m.x, m.y, m.z}) w.Put(f);
  w.PutArray(m.q);
  for (float f : {m.vx, m.vy, m.vz, m.rollspeed, m.pitchspeed, m.yawspeed}) w.Put(f);
  w.PutArray(m.pose_covariance);
  w.PutArray(m.velocity_covariance);
  w.Put(m.frame_id);
  w.Put(m.child_frame_id);
  w.Put(m.reset_counter);
  w.Put(m.estimator_type);
  w.Put(m.quality);
  return w.Take();
}

void DecodePayload(const std::vector<uint8_t>& payload, Odometry* m) {
  Reader r(payload, FullLength(Odometry::kId));
  m->time_usec = r.Get<uint64_t>();
  for (float* f : {&m->x, &m->y, &m->z}) *f = r.Get<float>();
  r.GetArray(&m->q);
  for (float* f : {&m->vx, &m->vy, &m->vz, &m->rollspeed, &m->pitchspeed, &m->yawspeed}) {
    *f = r.Get<float>();
  }
  r.GetArray(&m->pose_covariance);
  r.GetArray(&m->velocity_covariance);
  m->frame_id = r.Get<uint8_t>();
  m->child_frame_id = r.Get<uint8_t>();
  m->reset_counter = r.Get<uint8_t>();
  m->estimator_type = r.Get<uint8_t>();
  m->quality = r.Get<int8_t>();
}

std::vector<uint8_t> EncodePayload(const StatusText& m) {
  Writer w(FullLength(StatusText::kId));
  w.Put(m.severity);
  w.PutArray(m.text);
  w.Put(m.id);
  w.Put(m.chunk_seq);
  return w.Take();
}

void DecodePayload(const std::vector<uint8_t>& payload, StatusText* m) {
  Reader r(payload, FullLength(StatusText::kId));
  m->severity = r.Get<uint8_t>();
  r.GetArray(&m->text);
  m->id = r.Get<uint16_t>();
  m->chunk_seq = r.Get<uint8_t>();
}

std::vector<StatusText> StatusTextChunks(uint8_t severity, const std::string& text, uint16_t id) {
  const std::string line = text.substr(0, std::min(text.size(), kMaxStatusTextBytes));
  constexpr size_t kChunk = std::tuple_size_v<decltype(StatusText::text)>;
  std::vector<StatusText> out;
  if (line.size() <= kChunk || id == 0) {
    StatusText m;
    m.severity = severity;
    std::copy_n(line.begin(), std::min(line.size(), kChunk), m.text.begin());
    out.push_back(m);
    return out;
  }
  // Chunks of 50 bytes; the last one shorter, so null-terminated (zero-filled), or empty.
  for (size_t begin = 0; begin <= line.size(); begin += kChunk) {
    StatusText m;
    m.severity = severity;
    m.id = id;
    m.chunk_seq = static_cast<uint8_t>(out.size());
    const size_t n = std::min(kChunk, line.size() - begin);
    std::copy_n(line.begin() + static_cast<std::ptrdiff_t>(begin), n, m.text.begin());
    out.push_back(m);
  }
  return out;
}

bool StatusTextAssembler::Add(const StatusText& message, std::string* text, uint8_t* severity) {
  const auto end = std::find(message.text.begin(), message.text.end(), '\0');
  const std::string part(message.text.begin(), end);
  const bool last = end != message.text.end();
  if (message.id == 0) {
    if (pending_) ++dropped_;
    pending_ = false;
    *text = part;
    *severity = message.severity;
    return true;
  }
  if (!pending_ || message.id != id_ || message.chunk_seq != next_chunk_) {
    if (pending_) ++dropped_;
    pending_ = false;
    if (message.chunk_seq != 0) {
      ++dropped_;  // A text whose first chunks were lost.
      return false;
    }
    pending_ = true;
    id_ = message.id;
    next_chunk_ = 0;
    severity_ = message.severity;
    text_.clear();
  }
  text_ += part;
  ++next_chunk_;
  if (text_.size() > kMaxStatusTextBytes) {
    pending_ = false;
    ++dropped_;
    return false;
  }
  if (!last) return false;
  pending_ = false;
  *text = text_;
  *severity = severity_;
  return true;
}

}  // namespace vantage::mavlink
