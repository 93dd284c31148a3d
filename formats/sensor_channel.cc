#include "formats/sensor_channel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace vantage {

static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4,
              "the sensor channel sends IEEE 754 binary32 floats");
static_assert(std::numeric_limits<double>::is_iec559 && sizeof(double) == 8,
              "the sensor channel sends IEEE 754 binary64 doubles");

namespace {

// Byte offsets of the header fields (docs/onboard.md has the table).
constexpr size_t kOffVersion = 4;
constexpr size_t kOffKind = 5;
constexpr size_t kOffDatagramBytes = 6;
constexpr size_t kOffEpoch = 8;
constexpr size_t kOffSequence = 12;
constexpr size_t kOffFragmentIndex = 16;
constexpr size_t kOffFragmentCount = 18;
constexpr size_t kOffItemTotal = 20;
constexpr size_t kOffItemOffset = 24;
constexpr size_t kOffItemCount = 28;
constexpr size_t kOffTime = 32;
constexpr size_t kOffPosition = 40;
constexpr size_t kOffQuaternion = 64;
static_assert(kOffQuaternion + 4 * 8 == kSensorChannelScanHeaderBytes, "scan header layout");
static_assert(kOffTime + 8 == kSensorChannelCommonHeaderBytes, "common header layout");

constexpr size_t kMinDatagramBytes = kSensorChannelCommonHeaderBytes + kSensorChannelCrcBytes;
constexpr uint32_t kMaxFragments = std::numeric_limits<uint16_t>::max();
// How far a received quaternion's norm may be from 1 (a sender with float32 quaternions is
// within 1e-7).
constexpr double kUnitQuaternionTolerance = 1e-6;
// How far R^T R may be from the identity for the encoder to take R as a rotation.
constexpr double kRotationTolerance = 1e-6;
// Superseded epochs a stream remembers (their stragglers are stale).
constexpr size_t kRetiredEpochs = 8;

constexpr std::array<uint32_t, 256> MakeCrcTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t n = 0; n < 256; ++n) {
    uint32_t c = n;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table[n] = c;
  }
  return table;
}
constexpr std::array<uint32_t, 256> kCrcTable = MakeCrcTable();

void PutU16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void PutU32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
void PutU64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
void PutF32(uint8_t* p, float v) {
  uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  PutU32(p, bits);
}
void PutF64(uint8_t* p, double v) {
  uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  PutU64(p, bits);
}
uint16_t GetU16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t GetU32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t GetU64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
float GetF32(const uint8_t* p) {
  const uint32_t bits = GetU32(p);
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
double GetF64(const uint8_t* p) {
  const uint64_t bits = GetU64(p);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

size_t HeaderBytes(SensorChannelKind kind) {
  return kind == SensorChannelKind::kScan ? kSensorChannelScanHeaderBytes
                                          : kSensorChannelCommonHeaderBytes;
}
size_t ItemBytes(SensorChannelKind kind) {
  return kind == SensorChannelKind::kScan ? kSensorChannelPointBytes : kSensorChannelTrackBytes;
}
// Items that fit in one datagram of `max_datagram_bytes`.
size_t ItemsPerDatagram(SensorChannelKind kind, size_t max_datagram_bytes) {
  return (max_datagram_bytes - HeaderBytes(kind) - kSensorChannelCrcBytes) / ItemBytes(kind);
}
// Datagrams needed for `items` items (at least one, for an empty message).
uint64_t FragmentsFor(SensorChannelKind kind, uint64_t items, size_t max_datagram_bytes) {
  const uint64_t per = ItemsPerDatagram(kind, max_datagram_bytes);
  return items == 0 ? 1 : (items + per - 1) / per;
}

void ThrowIfInvalid(const SensorChannelOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw std::invalid_argument("SensorChannelOptions: " + problem);
}

// Splits `item_total` items into datagrams: the common header (time `t_s`), the kind's extra
// header bytes (written by write_tail into [40, header)), the items (write_item(i, p)), CRC.
template <typename WriteTail, typename WriteItem>
std::vector<std::vector<uint8_t>> Fragment(SensorChannelKind kind, double t_s, uint32_t item_total,
                                           uint32_t sequence, const SensorChannelOptions& options,
                                           const WriteTail& write_tail,
                                           const WriteItem& write_item) {
  const size_t header_bytes = HeaderBytes(kind);
  const size_t item_bytes = ItemBytes(kind);
  const size_t per = ItemsPerDatagram(kind, options.max_datagram_bytes);
  const uint64_t fragments = FragmentsFor(kind, item_total, options.max_datagram_bytes);
  if (fragments > kMaxFragments) {
    throw std::invalid_argument("sensor channel message needs more than 65535 datagrams");
  }
  std::vector<std::vector<uint8_t>> out(fragments);
  for (uint64_t f = 0; f < fragments; ++f) {
    const uint64_t first = f * per;
    const uint64_t count = std::min<uint64_t>(per, item_total - first);
    std::vector<uint8_t>& d = out[f];
    d.assign(header_bytes + count * item_bytes + kSensorChannelCrcBytes, 0);
    uint8_t* p = d.data();
    std::memcpy(p, kSensorChannelMagic, 4);
    p[kOffVersion] = kSensorChannelVersion;
    p[kOffKind] = static_cast<uint8_t>(kind);
    PutU16(p + kOffDatagramBytes, static_cast<uint16_t>(d.size()));
    PutU32(p + kOffEpoch, options.sender_epoch);
    PutU32(p + kOffSequence, sequence);
    PutU16(p + kOffFragmentIndex, static_cast<uint16_t>(f));
    PutU16(p + kOffFragmentCount, static_cast<uint16_t>(fragments));
    PutU32(p + kOffItemTotal, item_total);
    PutU32(p + kOffItemOffset, static_cast<uint32_t>(first));
    PutU32(p + kOffItemCount, static_cast<uint32_t>(count));
    PutF64(p + kOffTime, t_s);
    write_tail(p);
    for (uint64_t i = 0; i < count; ++i) {
      write_item(static_cast<size_t>(first + i), p + header_bytes + i * item_bytes);
    }
    const size_t body = d.size() - kSensorChannelCrcBytes;
    PutU32(p + body, SensorChannelCrc32(p, body));
  }
  return out;
}

bool TrackValuesValid(const uint8_t* p) {
  for (int k = 0; k < 9; ++k) {
    const float v = GetF32(p + 4 + 4 * k);
    if (!std::isfinite(v)) return false;
    if (k >= 6 && v < 0.0f) return false;  // half sizes
  }
  return true;
}

}  // namespace

std::string SensorChannelOptions::Validate() const {
  if (max_datagram_bytes < 256 || max_datagram_bytes > kSensorChannelMaxDatagramBytes) {
    return "max_datagram_bytes must be in [256, 65507]";
  }
  if (max_points_per_scan < 1 || max_points_per_scan > 10000000) {
    return "max_points_per_scan must be in [1, 10000000]";
  }
  if (max_tracks < 1 || max_tracks > 65535) return "max_tracks must be in [1, 65535]";
  if (max_pending_messages < 1 || max_pending_messages > 64) {
    return "max_pending_messages must be in [1, 64]";
  }
  if (max_ready_messages < 1 || max_ready_messages > 64) {
    return "max_ready_messages must be in [1, 64]";
  }
  if (FragmentsFor(SensorChannelKind::kScan, max_points_per_scan, max_datagram_bytes) >
      kMaxFragments) {
    return "max_points_per_scan needs more than 65535 datagrams of max_datagram_bytes";
  }
  return "";
}

uint32_t SensorChannelCrc32(const uint8_t* data, size_t size) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = kCrcTable[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::vector<std::vector<uint8_t>> EncodeScan(const SensorScan& scan, uint32_t sequence,
                                             const SensorChannelOptions& options) {
  ThrowIfInvalid(options);
  if (!std::isfinite(scan.t_s)) throw std::invalid_argument("scan t_s is not finite");
  if (!scan.T_WS.matrix().topRows<3>().allFinite()) {
    throw std::invalid_argument("scan T_WS is not finite");
  }
  const Eigen::Matrix3d R = scan.T_WS.linear();
  const double orthonormal_error =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(orthonormal_error <= kRotationTolerance) || !(R.determinant() > 0.0)) {
    throw std::invalid_argument("scan T_WS is not a rigid transform");
  }
  if (scan.points_S.size() > options.max_points_per_scan) {
    throw std::invalid_argument("scan has " + std::to_string(scan.points_S.size()) +
                                " points, more than max_points_per_scan " +
                                std::to_string(options.max_points_per_scan));
  }
  // One quaternion per rotation: w >= 0.
  Eigen::Quaterniond q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  q.normalize();
  const Eigen::Vector3d p_W = scan.T_WS.translation();
  const auto write_pose = [&](uint8_t* p) {
    for (int k = 0; k < 3; ++k) PutF64(p + kOffPosition + 8 * k, p_W[k]);
    PutF64(p + kOffQuaternion, q.w());
    PutF64(p + kOffQuaternion + 8, q.x());
    PutF64(p + kOffQuaternion + 16, q.y());
    PutF64(p + kOffQuaternion + 24, q.z());
  };
  const auto write_point = [&](size_t i, uint8_t* p) {
    for (int k = 0; k < 3; ++k) PutF32(p + 4 * k, scan.points_S[i][k]);
  };
  return Fragment(SensorChannelKind::kScan, scan.t_s, static_cast<uint32_t>(scan.points_S.size()),
                  sequence, options, write_pose, write_point);
}

std::vector<std::vector<uint8_t>> EncodeTracks(const SensorTracks& tracks, uint32_t sequence,
                                               const SensorChannelOptions& options) {
  ThrowIfInvalid(options);
  if (!std::isfinite(tracks.t_s)) throw std::invalid_argument("tracks t_s is not finite");
  if (tracks.tracks.size() > options.max_tracks) {
    throw std::invalid_argument("tracks message has " + std::to_string(tracks.tracks.size()) +
                                " tracks, more than max_tracks " +
                                std::to_string(options.max_tracks));
  }
  for (const SensorTrack& t : tracks.tracks) {
    if (!t.center_W.allFinite() || !t.velocity_W.allFinite() || !t.half_size_m.allFinite() ||
        (t.half_size_m.array() < 0.0f).any()) {
      throw std::invalid_argument("track " + std::to_string(t.id) +
                                  " has a non-finite value or a negative half size");
    }
  }
  const auto write_nothing = [](uint8_t*) {};
  const auto write_track = [&](size_t i, uint8_t* p) {
    const SensorTrack& t = tracks.tracks[i];
    PutU32(p, static_cast<uint32_t>(t.id));
    for (int k = 0; k < 3; ++k) {
      PutF32(p + 4 + 4 * k, t.center_W[k]);
      PutF32(p + 16 + 4 * k, t.velocity_W[k]);
      PutF32(p + 28 + 4 * k, t.half_size_m[k]);
    }
  };
  return Fragment(SensorChannelKind::kTracks, tracks.t_s,
                  static_cast<uint32_t>(tracks.tracks.size()), sequence, options, write_nothing,
                  write_track);
}

const char* SensorChannelPushName(SensorChannelPush result) {
  switch (result) {
    case SensorChannelPush::kAccepted:
      return "accepted";
    case SensorChannelPush::kCompleted:
      return "completed";
    case SensorChannelPush::kTruncated:
      return "truncated";
    case SensorChannelPush::kBadMagic:
      return "bad_magic";
    case SensorChannelPush::kBadChecksum:
      return "bad_checksum";
    case SensorChannelPush::kBadVersion:
      return "bad_version";
    case SensorChannelPush::kMalformed:
      return "malformed";
    case SensorChannelPush::kBadValue:
      return "bad_value";
    case SensorChannelPush::kOverLimit:
      return "over_limit";
    case SensorChannelPush::kDuplicate:
      return "duplicate";
    case SensorChannelPush::kStale:
      return "stale";
    case SensorChannelPush::kInconsistent:
      return "inconsistent";
  }
  return "unknown";
}

// The fields of a datagram that passed every check of its own.
struct SensorChannelDecoder::Header {
  SensorChannelKind kind = SensorChannelKind::kScan;
  uint32_t epoch = 0;
  uint32_t sequence = 0;
  uint32_t fragment_index = 0;
  uint32_t fragment_count = 0;
  uint32_t item_total = 0;
  uint32_t item_offset = 0;
  uint32_t item_count = 0;
  size_t header_bytes = 0;
  size_t item_bytes = 0;
};

// Checks one datagram on its own and fills `h`. Returns kAccepted when it passes.
SensorChannelPush SensorChannelDecoder::Parse(const uint8_t* data, size_t size,
                                              const SensorChannelOptions& options, Header* h) {
  if (std::memcmp(data, kSensorChannelMagic, std::min<size_t>(size, 4)) != 0) {
    return SensorChannelPush::kBadMagic;
  }
  if (size < kOffDatagramBytes + 2) return SensorChannelPush::kTruncated;
  const size_t stated = GetU16(data + kOffDatagramBytes);
  if (size < stated) return SensorChannelPush::kTruncated;
  if (size > stated) return SensorChannelPush::kMalformed;
  if (size < kMinDatagramBytes) return SensorChannelPush::kTruncated;
  const size_t body = size - kSensorChannelCrcBytes;
  if (SensorChannelCrc32(data, body) != GetU32(data + body)) {
    return SensorChannelPush::kBadChecksum;
  }
  if (data[kOffVersion] != kSensorChannelVersion) return SensorChannelPush::kBadVersion;
  const uint8_t kind = data[kOffKind];
  if (kind != static_cast<uint8_t>(SensorChannelKind::kScan) &&
      kind != static_cast<uint8_t>(SensorChannelKind::kTracks)) {
    return SensorChannelPush::kMalformed;
  }
  h->kind = static_cast<SensorChannelKind>(kind);
  h->header_bytes = HeaderBytes(h->kind);
  h->item_bytes = ItemBytes(h->kind);
  if (size < h->header_bytes + kSensorChannelCrcBytes) return SensorChannelPush::kTruncated;
  h->epoch = GetU32(data + kOffEpoch);
  h->sequence = GetU32(data + kOffSequence);
  h->fragment_index = GetU16(data + kOffFragmentIndex);
  h->fragment_count = GetU16(data + kOffFragmentCount);
  h->item_total = GetU32(data + kOffItemTotal);
  h->item_offset = GetU32(data + kOffItemOffset);
  h->item_count = GetU32(data + kOffItemCount);
  const size_t payload = body - h->header_bytes;
  if (payload % h->item_bytes != 0 || payload / h->item_bytes != h->item_count) {
    return SensorChannelPush::kMalformed;
  }
  if (h->fragment_count == 0 || h->fragment_index >= h->fragment_count) {
    return SensorChannelPush::kMalformed;
  }
  const uint32_t limit =
      h->kind == SensorChannelKind::kScan ? options.max_points_per_scan : options.max_tracks;
  if (h->item_total > limit) return SensorChannelPush::kOverLimit;
  if (h->item_total == 0) {
    // An empty message is one empty datagram: items in it would be written past an empty
    // buffer (found by the fuzz harness at 1.4e5 executions, flagged by UBSan).
    if (h->fragment_count != 1 || h->item_offset != 0 || h->item_count != 0) {
      return SensorChannelPush::kMalformed;
    }
  } else if (h->item_count == 0 || h->fragment_count > h->item_total ||
             uint64_t{h->item_offset} + h->item_count > h->item_total) {
    // Every fragment carries items, so a message has at most as many fragments as items:
    // what the decoder allocates follows from item_total, which is within the limit.
    return SensorChannelPush::kMalformed;
  }
  if (!std::isfinite(GetF64(data + kOffTime))) return SensorChannelPush::kBadValue;
  if (h->kind == SensorChannelKind::kScan) {
    double norm2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(GetF64(data + kOffPosition + 8 * k))) return SensorChannelPush::kBadValue;
    }
    for (int k = 0; k < 4; ++k) {
      const double c = GetF64(data + kOffQuaternion + 8 * k);
      if (!std::isfinite(c)) return SensorChannelPush::kBadValue;
      norm2 += c * c;
    }
    if (!(std::abs(std::sqrt(norm2) - 1.0) <= kUnitQuaternionTolerance)) {
      return SensorChannelPush::kBadValue;
    }
  } else {
    for (uint32_t i = 0; i < h->item_count; ++i) {
      if (!TrackValuesValid(data + h->header_bytes + i * h->item_bytes)) {
        return SensorChannelPush::kBadValue;
      }
    }
  }
  return SensorChannelPush::kAccepted;
}

SensorChannelDecoder::SensorChannelDecoder(const SensorChannelOptions& options)
    : options_(options) {
  ThrowIfInvalid(options_);
}

SensorChannelPush SensorChannelDecoder::Count(SensorChannelPush result) {
  switch (result) {
    case SensorChannelPush::kAccepted:
    case SensorChannelPush::kCompleted:
      ++stats_.accepted;
      break;
    case SensorChannelPush::kTruncated:
      ++stats_.truncated;
      break;
    case SensorChannelPush::kBadMagic:
      ++stats_.bad_magic;
      break;
    case SensorChannelPush::kBadChecksum:
      ++stats_.bad_checksum;
      break;
    case SensorChannelPush::kBadVersion:
      ++stats_.bad_version;
      break;
    case SensorChannelPush::kMalformed:
      ++stats_.malformed;
      break;
    case SensorChannelPush::kBadValue:
      ++stats_.bad_value;
      break;
    case SensorChannelPush::kOverLimit:
      ++stats_.over_limit;
      break;
    case SensorChannelPush::kDuplicate:
      ++stats_.duplicates;
      break;
    case SensorChannelPush::kStale:
      ++stats_.stale;
      break;
    case SensorChannelPush::kInconsistent:
      ++stats_.inconsistent;
      break;
  }
  return result;
}

SensorChannelPush SensorChannelDecoder::Push(const uint8_t* data, size_t size) {
  ++stats_.datagrams;
  if (data == nullptr || size == 0) return Count(SensorChannelPush::kTruncated);
  Header header;
  const SensorChannelPush parsed = Parse(data, size, options_, &header);
  if (parsed != SensorChannelPush::kAccepted) return Count(parsed);
  Stream* stream = header.kind == SensorChannelKind::kScan ? &scans_ : &tracks_;
  return Count(Reassemble(header, data, stream));
}

SensorChannelPush SensorChannelDecoder::Reassemble(const Header& header, const uint8_t* data,
                                                   Stream* stream) {
  // Epochs: a new one means the sender restarted; its sequence numbers start afresh.
  if (!stream->has_epoch) {
    stream->has_epoch = true;
    stream->epoch = header.epoch;
  } else if (header.epoch != stream->epoch) {
    const auto& retired = stream->retired_epochs;
    if (std::find(retired.begin(), retired.end(), header.epoch) != retired.end()) {
      return SensorChannelPush::kStale;
    }
    stream->retired_epochs.push_back(stream->epoch);
    if (stream->retired_epochs.size() > kRetiredEpochs) stream->retired_epochs.pop_front();
    stream->epoch = header.epoch;
    stats_.incomplete_dropped += stream->pending.size();
    stream->pending.clear();
    stream->has_delivered = false;
    ++stats_.epoch_changes;
  }
  if (stream->has_delivered && header.sequence <= stream->last_delivered) {
    return header.sequence == stream->last_delivered ? SensorChannelPush::kDuplicate
                                                     : SensorChannelPush::kStale;
  }

  std::vector<uint8_t> signature(data + kOffFragmentCount, data + kOffItemOffset);
  signature.insert(signature.end(), data + kOffTime, data + header.header_bytes);

  std::vector<Pending>& pending = stream->pending;
  auto it = std::find_if(pending.begin(), pending.end(),
                         [&](const Pending& p) { return p.sequence == header.sequence; });
  if (it == pending.end()) {
    if (pending.size() >= static_cast<size_t>(options_.max_pending_messages)) {
      auto oldest = std::min_element(
          pending.begin(), pending.end(),
          [](const Pending& a, const Pending& b) { return a.sequence < b.sequence; });
      if (header.sequence < oldest->sequence) return SensorChannelPush::kStale;
      pending.erase(oldest);
      ++stats_.incomplete_dropped;
    }
    Pending fresh;
    fresh.sequence = header.sequence;
    fresh.signature = std::move(signature);
    // Bounded: item_total is within max_points_per_scan / max_tracks, and fragment_count is
    // at most item_total (or 1), both checked by Parse.
    fresh.items.assign(size_t{header.item_total} * header.item_bytes, 0);
    fresh.fragment_offset.assign(header.fragment_count, 0);
    fresh.fragment_items.assign(header.fragment_count, 0);
    fresh.received.assign(header.fragment_count, 0);
    pending.push_back(std::move(fresh));
    it = pending.end() - 1;
  } else {
    if (it->signature != signature) return SensorChannelPush::kInconsistent;
    if (it->received[header.fragment_index]) return SensorChannelPush::kDuplicate;
  }

  Pending& m = *it;
  if (header.item_count > 0) {
    std::memcpy(m.items.data() + size_t{header.item_offset} * header.item_bytes,
                data + header.header_bytes, size_t{header.item_count} * header.item_bytes);
  }
  m.fragment_offset[header.fragment_index] = header.item_offset;
  m.fragment_items[header.fragment_index] = header.item_count;
  m.received[header.fragment_index] = 1;
  ++m.fragments_received;
  if (m.fragments_received < header.fragment_count) return SensorChannelPush::kAccepted;

  // Complete: the fragments must tile the items in fragment order, without gap or overlap.
  uint64_t next = 0;
  bool tiled = true;
  for (uint32_t f = 0; f < header.fragment_count && tiled; ++f) {
    tiled = m.fragment_offset[f] == next;
    next += m.fragment_items[f];
  }
  if (!tiled || next != header.item_total) {
    pending.erase(it);
    ++stats_.incomplete_dropped;
    return SensorChannelPush::kMalformed;
  }
  Deliver(header, data, m);
  // The message is delivered; it and every older pending one leave the table.
  const uint32_t sequence = header.sequence;
  const auto older = [&](const Pending& p) { return p.sequence <= sequence; };
  stats_.incomplete_dropped +=
      static_cast<uint64_t>(std::count_if(pending.begin(), pending.end(), older)) - 1;
  pending.erase(std::remove_if(pending.begin(), pending.end(), older), pending.end());
  stream->has_delivered = true;
  stream->last_delivered = sequence;
  return SensorChannelPush::kCompleted;
}

void SensorChannelDecoder::Deliver(const Header& header, const uint8_t* data,
                                   const Pending& message) {
  const size_t max_ready = static_cast<size_t>(options_.max_ready_messages);
  const double t_s = GetF64(data + kOffTime);
  const uint8_t* item = message.items.data();
  if (header.kind == SensorChannelKind::kScan) {
    SensorScan scan;
    scan.t_s = t_s;
    const Eigen::Vector3d p_W(GetF64(data + kOffPosition), GetF64(data + kOffPosition + 8),
                              GetF64(data + kOffPosition + 16));
    const Eigen::Quaterniond q(GetF64(data + kOffQuaternion), GetF64(data + kOffQuaternion + 8),
                               GetF64(data + kOffQuaternion + 16),
                               GetF64(data + kOffQuaternion + 24));
    scan.T_WS.linear() = q.normalized().toRotationMatrix();
    scan.T_WS.translation() = p_W;
    scan.points_S.resize(header.item_total);
    for (Eigen::Vector3f& p_S : scan.points_S) {
      p_S = Eigen::Vector3f(GetF32(item), GetF32(item + 4), GetF32(item + 8));
      item += kSensorChannelPointBytes;
    }
    ready_scans_.push_back(std::move(scan));
    ++stats_.scans_completed;
    if (ready_scans_.size() > max_ready) {
      ready_scans_.pop_front();
      ++stats_.unread_dropped;
    }
  } else {
    SensorTracks tracks;
    tracks.t_s = t_s;
    tracks.tracks.resize(header.item_total);
    for (SensorTrack& t : tracks.tracks) {
      t.id = static_cast<int32_t>(GetU32(item));
      for (int k = 0; k < 3; ++k) {
        t.center_W[k] = GetF32(item + 4 + 4 * k);
        t.velocity_W[k] = GetF32(item + 16 + 4 * k);
        t.half_size_m[k] = GetF32(item + 28 + 4 * k);
      }
      item += kSensorChannelTrackBytes;
    }
    ready_tracks_.push_back(std::move(tracks));
    ++stats_.tracks_completed;
    if (ready_tracks_.size() > max_ready) {
      ready_tracks_.pop_front();
      ++stats_.unread_dropped;
    }
  }
}

std::optional<SensorScan> SensorChannelDecoder::PopScan() {
  if (ready_scans_.empty()) return std::nullopt;
  std::optional<SensorScan> scan(std::move(ready_scans_.front()));
  ready_scans_.pop_front();
  return scan;
}

std::optional<SensorTracks> SensorChannelDecoder::PopTracks() {
  if (ready_tracks_.empty()) return std::nullopt;
  std::optional<SensorTracks> tracks(std::move(ready_tracks_.front()));
  ready_tracks_.pop_front();
  return tracks;
}

}  // namespace vantage
