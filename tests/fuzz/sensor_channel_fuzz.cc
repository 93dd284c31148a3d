// libFuzzer harness for the sensor channel's decoder (formats/sensor_channel.h). The input is
// one configuration byte, then datagrams, each after a little-endian u16 prefix: its low 15
// bits are the datagram's length (the last one may be cut short by the end of the input), its
// top bit asks the harness to reseal the datagram (write the length field and the CRC-32), so
// that the fuzzer gets past the checksum to the counts and the reassembly. Configuration byte:
//   bits 0-1  max_pending_messages - 1      bits 2-3  max_ready_messages - 1
//   bit 4     small limits (64 points, 8 tracks)
//   bit 5     pop after every datagram (else only at the end)
// Every datagram is copied to a buffer of exactly its size, so a read past its end is caught.
// Every message that comes out is checked (finite time and pose, within the limits), encoded
// again and decoded by a fresh decoder, which must give it back unchanged.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <vector>

#include "formats/sensor_channel.h"

namespace {

using vantage::SensorChannelDecoder;
using vantage::SensorChannelOptions;
using vantage::SensorChannelPush;
using vantage::SensorScan;
using vantage::SensorTracks;

void Require(bool condition) {
  if (!condition) std::abort();
}

void CheckBalanced(const SensorChannelDecoder& decoder) {
  const vantage::SensorChannelStats& s = decoder.stats();
  Require(s.datagrams == s.accepted + s.dropped());
  Require(decoder.pending_messages() <= 2 * size_t(decoder.options().max_pending_messages));
}

bool SameBits(const void* a, const void* b, size_t n) { return std::memcmp(a, b, n) == 0; }

// Decodes `datagrams` with a fresh decoder; the last one must complete the message.
SensorChannelDecoder DecodeAgain(const std::vector<std::vector<uint8_t>>& datagrams,
                                 const SensorChannelOptions& options) {
  SensorChannelDecoder decoder(options);
  for (size_t i = 0; i < datagrams.size(); ++i) {
    const SensorChannelPush result = decoder.Push(datagrams[i]);
    Require(result == (i + 1 == datagrams.size() ? SensorChannelPush::kCompleted
                                                 : SensorChannelPush::kAccepted));
  }
  return decoder;
}

void CheckScan(const SensorScan& scan, const SensorChannelOptions& options) {
  Require(scan.points_S.size() <= options.max_points_per_scan);
  Require(std::isfinite(scan.t_s));
  Require(scan.T_WS.matrix().allFinite());
  const Eigen::Matrix3d R = scan.T_WS.linear();
  Require((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9);
  std::vector<std::vector<uint8_t>> again;
  try {
    again = vantage::EncodeScan(scan, 1, options);
  } catch (const std::invalid_argument&) {
    std::abort();  // whatever the decoder delivers, the encoder must take
  }
  SensorChannelDecoder decoder = DecodeAgain(again, options);
  const std::optional<SensorScan> back = decoder.PopScan();
  Require(back.has_value());
  Require(SameBits(&back->t_s, &scan.t_s, sizeof scan.t_s));
  Require(back->points_S.size() == scan.points_S.size());
  Require(scan.points_S.empty() || SameBits(back->points_S.data(), scan.points_S.data(),
                                            scan.points_S.size() * sizeof(Eigen::Vector3f)));
  Require(back->T_WS.translation() == scan.T_WS.translation());
  Require((back->T_WS.linear() - R).cwiseAbs().maxCoeff() < 1e-12);
}

void CheckTracks(const SensorTracks& tracks, const SensorChannelOptions& options) {
  Require(tracks.tracks.size() <= options.max_tracks);
  Require(std::isfinite(tracks.t_s));
  for (const vantage::SensorTrack& t : tracks.tracks) {
    Require(t.center_W.allFinite() && t.velocity_W.allFinite() && t.half_size_m.allFinite());
    Require((t.half_size_m.array() >= 0.0f).all());
  }
  std::vector<std::vector<uint8_t>> again;
  try {
    again = vantage::EncodeTracks(tracks, 1, options);
  } catch (const std::invalid_argument&) {
    std::abort();
  }
  SensorChannelDecoder decoder = DecodeAgain(again, options);
  const std::optional<SensorTracks> back = decoder.PopTracks();
  Require(back.has_value());
  Require(SameBits(&back->t_s, &tracks.t_s, sizeof tracks.t_s));
  Require(back->tracks.size() == tracks.tracks.size());
  for (size_t i = 0; i < tracks.tracks.size(); ++i) {
    const vantage::SensorTrack &a = back->tracks[i], &b = tracks.tracks[i];
    Require(a.id == b.id && SameBits(a.center_W.data(), b.center_W.data(), 12) &&
            SameBits(a.velocity_W.data(), b.velocity_W.data(), 12) &&
            SameBits(a.half_size_m.data(), b.half_size_m.data(), 12));
  }
}

// Pops and checks everything the decoder holds.
void Drain(SensorChannelDecoder* decoder) {
  while (std::optional<SensorScan> scan = decoder->PopScan()) {
    CheckScan(*scan, decoder->options());
  }
  while (std::optional<SensorTracks> tracks = decoder->PopTracks()) {
    CheckTracks(*tracks, decoder->options());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t config = data[0];
  SensorChannelOptions options;
  options.max_pending_messages = 1 + (config & 3);
  options.max_ready_messages = 1 + ((config >> 2) & 3);
  if (config & 0x10) {
    options.max_points_per_scan = 64;
    options.max_tracks = 8;
  }
  const bool pop_every_datagram = (config & 0x20) != 0;
  SensorChannelDecoder decoder(options);
  size_t pos = 1;
  while (pos + 2 <= size) {
    const uint16_t prefix = static_cast<uint16_t>(data[pos] | (data[pos + 1] << 8));
    pos += 2;
    const size_t length = std::min<size_t>(prefix & 0x7FFFu, size - pos);
    std::vector<uint8_t> datagram(data + pos, data + pos + length);
    pos += length;
    if ((prefix & 0x8000u) && length >= 12) {
      datagram[6] = static_cast<uint8_t>(length);
      datagram[7] = static_cast<uint8_t>(length >> 8);
      const uint32_t crc = vantage::SensorChannelCrc32(datagram.data(), length - 4);
      for (int i = 0; i < 4; ++i) datagram[length - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
    }
    const SensorChannelPush result = decoder.Push(datagram.data(), datagram.size());
    Require(vantage::SensorChannelPushName(result) != nullptr);
    CheckBalanced(decoder);
    if (pop_every_datagram) Drain(&decoder);
  }
  Drain(&decoder);
  Require(!decoder.PopScan().has_value() && !decoder.PopTracks().has_value());
  return 0;
}
