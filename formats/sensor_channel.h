#pragma once
// The sensor channel (docs/onboard.md, "The sensor channel"): the UDP datagrams that bring LiDAR
// scans and dynamic-obstacle tracks to vantage-fly, from a LiDAR driver, a ROS 2 bridge or
// `vantage sim`. Bytes in, bytes out: no sockets here. Little-endian, versioned, every datagram
// sealed by a CRC-32; a message larger than one datagram is split into fragments that the
// decoder reassembles, tolerating loss, duplication and reordering with bounded memory.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vantage {

/// The first four bytes of every datagram.
inline constexpr char kSensorChannelMagic[4] = {'V', 'S', 'C', 'H'};
/// The format version this code writes and the only one it reads.
inline constexpr uint8_t kSensorChannelVersion = 1;

/// What a datagram carries (byte 5).
enum class SensorChannelKind : uint8_t {
  kScan = 1,    ///< A fragment of a LiDAR scan.
  kTracks = 2,  ///< A fragment of a list of obstacle tracks.
};

// Layout sizes [bytes]; docs/onboard.md has the table.
inline constexpr size_t kSensorChannelCommonHeaderBytes = 40;  ///< Also the tracks header.
inline constexpr size_t kSensorChannelScanHeaderBytes = 96;    ///< Common header + pose.
inline constexpr size_t kSensorChannelPointBytes = 12;         ///< x, y, z as float32.
inline constexpr size_t kSensorChannelTrackBytes = 40;         ///< id + 9 float32.
inline constexpr size_t kSensorChannelCrcBytes = 4;            ///< Trailing CRC-32.
/// Largest UDP payload over IPv4 (65535 - 20 - 8).
inline constexpr size_t kSensorChannelMaxDatagramBytes = 65507;

/// One LiDAR scan: returns in the sensor frame S and the sensor pose, p_W = T_WS * p_S.
struct SensorScan {
  /// Time of the scan on the sender's clock [s].
  double t_s = 0.0;
  /// Pose of the sensor in the world frame W (ENU) [m]. Must be a rigid transform.
  Eigen::Isometry3d T_WS = Eigen::Isometry3d::Identity();
  /// Returns [m, S]. Sent bit for bit, non-finite values included.
  std::vector<Eigen::Vector3f> points_S;
};

/// One moving obstacle: an axis-aligned box moving at constant velocity. World frame (ENU).
struct SensorTrack {
  int32_t id = -1;
  Eigen::Vector3f center_W = Eigen::Vector3f::Zero();     ///< [m]
  Eigen::Vector3f velocity_W = Eigen::Vector3f::Zero();   ///< [m/s]
  Eigen::Vector3f half_size_m = Eigen::Vector3f::Zero();  ///< Half extents, >= 0 [m].
};

/// The tracks perception reports at one time. An empty list is a message too: "no obstacles".
struct SensorTracks {
  /// Time of the observation on the sender's clock [s].
  double t_s = 0.0;
  std::vector<SensorTrack> tracks;
};

struct SensorChannelOptions {
  /// Largest datagram the encoder writes [bytes of UDP payload], in [256, 65507]. Default 1472:
  /// one Ethernet MTU (1500) less the IPv4 (20) and UDP (8) headers, so that no datagram is
  /// split by IP (114 points or 35 tracks per datagram). The decoder reads datagrams of any
  /// size up to 65507 whatever this says.
  size_t max_datagram_bytes = 1472;
  /// Most points in one scan, in [1, 10,000,000]: the encoder refuses larger scans, the
  /// decoder drops them (and never allocates for more). Default 200,000.
  uint32_t max_points_per_scan = 200000;
  /// Most tracks in one tracks message, in [1, 65535]; as above. Default 256.
  uint32_t max_tracks = 256;
  /// Decoder: incomplete messages of each kind held while their fragments arrive, in [1, 64].
  /// When a new one arrives and the table is full, the oldest (lowest sequence) is discarded.
  /// Default 4 (at 10 Hz, 0.4 s of reordering).
  int max_pending_messages = 4;
  /// Decoder: completed messages of each kind waiting for PopScan / PopTracks, in [1, 64];
  /// when full, the oldest unread one is discarded. Default 4.
  int max_ready_messages = 4;
  /// Encoder: the sender's epoch, written in every datagram. A sender picks a new value each
  /// time it starts (random, or its start time in seconds), so that a receiver that saw its
  /// earlier life takes sequence numbers starting again from 0 as new. Default 0.
  uint32_t sender_epoch = 0;

  /// "" when every field is in range, else a message naming the first field that is not.
  std::string Validate() const;
};

/// CRC-32 as in zlib, Ethernet and PNG (reflected polynomial 0xEDB88320, initial value and
/// final xor 0xFFFFFFFF): Python's zlib.crc32. "123456789" gives 0xCBF43926.
uint32_t SensorChannelCrc32(const uint8_t* data, size_t size);

/// The datagrams of one scan, in fragment order, each at most options.max_datagram_bytes.
/// `sequence` numbers the sender's scans (one more per scan; gaps are fine). Throws
/// std::invalid_argument for invalid options, a non-finite time or pose, a pose that is not a
/// rigid transform, or more points than options.max_points_per_scan.
std::vector<std::vector<uint8_t>> EncodeScan(const SensorScan& scan, uint32_t sequence,
                                             const SensorChannelOptions& options = {});

/// The datagrams of one tracks message (usually one), as EncodeScan. Throws
/// std::invalid_argument for invalid options, a non-finite time or track value, a negative half
/// size, or more tracks than options.max_tracks.
std::vector<std::vector<uint8_t>> EncodeTracks(const SensorTracks& tracks, uint32_t sequence,
                                               const SensorChannelOptions& options = {});

/// What SensorChannelDecoder::Push did with a datagram.
enum class SensorChannelPush {
  kAccepted,      ///< Stored; its message still misses fragments.
  kCompleted,     ///< Stored, and it completed a message: PopScan / PopTracks has it.
  kTruncated,     ///< Shorter than its header, or than the length it states.
  kBadMagic,      ///< Not a sensor channel datagram.
  kBadChecksum,   ///< The CRC-32 does not match: corrupted.
  kBadVersion,    ///< A format version this decoder does not read.
  kMalformed,     ///< Unknown kind, longer than stated, or counts that do not add up.
  kBadValue,      ///< Non-finite time or pose, non-unit quaternion, bad track values.
  kOverLimit,     ///< More points or tracks than the options allow.
  kDuplicate,     ///< A fragment already held, or one of the message delivered last.
  kStale,         ///< Older than the newest delivered message, or of a superseded epoch.
  kInconsistent,  ///< Disagrees with the other fragments of its message (time, pose, counts).
};

/// "accepted", "completed", "truncated", ... (the enumerator without its k, snake_case).
const char* SensorChannelPushName(SensorChannelPush result);

/// True for the results that drop the datagram (everything but accepted and completed).
inline bool IsDropped(SensorChannelPush result) {
  return result != SensorChannelPush::kAccepted && result != SensorChannelPush::kCompleted;
}

/// The decoder's counters. Every datagram is counted once in `datagrams` and once in either
/// `accepted` or one of the drop reasons, so datagrams == accepted + dropped().
struct SensorChannelStats {
  uint64_t datagrams = 0;  ///< Every Push.
  uint64_t accepted = 0;   ///< Results kAccepted and kCompleted.
  uint64_t truncated = 0;
  uint64_t bad_magic = 0;
  uint64_t bad_checksum = 0;
  uint64_t bad_version = 0;
  uint64_t malformed = 0;
  uint64_t bad_value = 0;
  uint64_t over_limit = 0;
  uint64_t duplicates = 0;
  uint64_t stale = 0;
  uint64_t inconsistent = 0;
  /// Messages (not datagrams):
  uint64_t scans_completed = 0;
  uint64_t tracks_completed = 0;
  /// Incomplete messages discarded: overtaken by a newer complete one, evicted from a full
  /// pending table, left behind by an epoch change, or whose fragments did not tile.
  uint64_t incomplete_dropped = 0;
  /// Completed messages discarded unread because the ready queue was full.
  uint64_t unread_dropped = 0;
  /// Times a sender started a new epoch (the first epoch seen is not counted).
  uint64_t epoch_changes = 0;

  /// The datagrams dropped, all reasons.
  uint64_t dropped() const {
    return truncated + bad_magic + bad_checksum + bad_version + malformed + bad_value + over_limit +
           duplicates + stale + inconsistent;
  }
};

/// Reassembles scans and tracks from datagrams pushed one at a time, in any order. Scans and
/// tracks are independent streams (one sender each), ordered by (epoch, sequence): a message is
/// delivered at most once, and never after a newer one of its kind. Memory is bounded by the
/// options: at most max_pending_messages + max_ready_messages messages of each kind, none with
/// more than max_points_per_scan points or max_tracks tracks. Deterministic.
class SensorChannelDecoder {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  explicit SensorChannelDecoder(const SensorChannelOptions& options = {});

  /// Takes one datagram (the whole UDP payload).
  SensorChannelPush Push(const uint8_t* data, size_t size);
  SensorChannelPush Push(const std::vector<uint8_t>& datagram) {
    return Push(datagram.data(), datagram.size());
  }

  /// The oldest completed scan not yet popped, if any.
  std::optional<SensorScan> PopScan();
  /// The oldest completed tracks message not yet popped, if any.
  std::optional<SensorTracks> PopTracks();

  /// Incomplete messages held, scans and tracks together.
  size_t pending_messages() const { return scans_.pending.size() + tracks_.pending.size(); }
  const SensorChannelStats& stats() const { return stats_; }
  const SensorChannelOptions& options() const { return options_; }

 private:
  // A message whose fragments are arriving.
  struct Pending {
    uint32_t sequence = 0;
    // The bytes every fragment of the message must repeat: fragment count, item total, time
    // and (scans) pose.
    std::vector<uint8_t> signature;
    std::vector<uint8_t> items;  // item_total * item size, filled as fragments arrive
    std::vector<uint32_t> fragment_offset;
    std::vector<uint32_t> fragment_items;
    std::vector<uint8_t> received;  // per fragment, 0 or 1
    uint32_t fragments_received = 0;
  };
  // One kind's ordering state.
  struct Stream {
    bool has_epoch = false;
    uint32_t epoch = 0;
    std::deque<uint32_t> retired_epochs;  // the last few superseded epochs, newest last
    bool has_delivered = false;
    uint32_t last_delivered = 0;
    std::vector<Pending> pending;
  };
  struct Header;

  static SensorChannelPush Parse(const uint8_t* data, size_t size,
                                 const SensorChannelOptions& options, Header* h);
  SensorChannelPush Count(SensorChannelPush result);
  SensorChannelPush Reassemble(const Header& header, const uint8_t* data, Stream* stream);
  void Deliver(const Header& header, const uint8_t* data, const Pending& message);

  SensorChannelOptions options_;
  SensorChannelStats stats_;
  Stream scans_;
  Stream tracks_;
  std::deque<SensorScan> ready_scans_;
  std::deque<SensorTracks> ready_tracks_;
};

}  // namespace vantage
