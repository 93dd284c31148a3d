#pragma once

// Helpers shared by sensor_channel_test.cc and sensor_channel_decoder_test.cc.

#include "formats/sensor_channel.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace vantage {
namespace sensor_channel_test {

using Datagram = std::vector<uint8_t>;
using Push = SensorChannelPush;

// Byte offsets (docs/onboard.md, "Layout").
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

// Writes the `n` low bytes of `v` at `at`, little-endian (the edits stay inside the datagram).
inline void PutLittleEndian(Datagram* d, size_t at, uint64_t v, size_t n) {
  if (at + n > d->size()) throw std::out_of_range("edit past the end of the datagram");
  for (size_t i = 0; i < n; ++i) d->data()[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
inline void PutU16(Datagram* d, size_t at, uint16_t v) { PutLittleEndian(d, at, v, 2); }
inline void PutU32(Datagram* d, size_t at, uint32_t v) { PutLittleEndian(d, at, v, 4); }
inline void PutF64(Datagram* d, size_t at, double v) {
  uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  PutLittleEndian(d, at, bits, 8);
}
inline uint32_t GetU32(const Datagram& d, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | d[at + i];
  return v;
}
inline uint16_t GetU16(const Datagram& d, size_t at) {
  return static_cast<uint16_t>(d[at] | (d[at + 1] << 8));
}

// After an edit: the length field and the CRC made right again, as a lying sender would.
inline void Reseal(Datagram* d) {
  PutU16(d, kOffDatagramBytes, static_cast<uint16_t>(d->size()));
  const size_t body = d->size() - 4;
  PutU32(d, body, SensorChannelCrc32(d->data(), body));
}

inline uint32_t FloatBits(float v) {
  uint32_t bits = 0;
  std::memcpy(&bits, &v, 4);
  return bits;
}

// A scan of `n` points with a yawed, translated pose; the points differ in every coordinate.
inline SensorScan MakeScan(size_t n, double t_s = 3.25) {
  SensorScan scan;
  scan.t_s = t_s;
  scan.T_WS = Eigen::Translation3d(12.0, -4.5, 1.75) *
              Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
              Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY());
  for (size_t i = 0; i < n; ++i) {
    const float f = static_cast<float>(i);
    scan.points_S.emplace_back(0.5f + 0.01f * f, -2.0f + 0.003f * f, 0.25f - 0.0007f * f);
  }
  return scan;
}

inline SensorTracks MakeTracks(size_t n, double t_s = 8.5) {
  SensorTracks tracks;
  tracks.t_s = t_s;
  for (size_t i = 0; i < n; ++i) {
    SensorTrack t;
    const float f = static_cast<float>(i);
    t.id = static_cast<int32_t>(100 + i);
    t.center_W = Eigen::Vector3f(1.0f + f, -2.0f * f, 0.9f);
    t.velocity_W = Eigen::Vector3f(0.5f, -0.25f * f, 0.0f);
    t.half_size_m = Eigen::Vector3f(0.25f, 0.3f, 0.9f + 0.01f * f);
    tracks.tracks.push_back(t);
  }
  return tracks;
}

// Points equal bit for bit (so NaNs compare too).
inline void ExpectSamePoints(const std::vector<Eigen::Vector3f>& a,
                             const std::vector<Eigen::Vector3f>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(FloatBits(a[i][k]), FloatBits(b[i][k])) << "point " << i << " coordinate " << k;
    }
  }
}

inline void ExpectSameScan(const SensorScan& a, const SensorScan& b) {
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_TRUE(a.T_WS.translation() == b.T_WS.translation());  // f64 on the wire: exact
  EXPECT_LT((a.T_WS.linear() - b.T_WS.linear()).cwiseAbs().maxCoeff(), 1e-15);
  ExpectSamePoints(a.points_S, b.points_S);
}

inline void ExpectSameTracks(const SensorTracks& a, const SensorTracks& b) {
  EXPECT_EQ(a.t_s, b.t_s);
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (size_t i = 0; i < a.tracks.size(); ++i) {
    EXPECT_EQ(a.tracks[i].id, b.tracks[i].id);
    EXPECT_TRUE(a.tracks[i].center_W == b.tracks[i].center_W);
    EXPECT_TRUE(a.tracks[i].velocity_W == b.tracks[i].velocity_W);
    EXPECT_TRUE(a.tracks[i].half_size_m == b.tracks[i].half_size_m);
  }
}

// Every datagram is counted once: accepted or one drop reason.
inline void ExpectBalanced(const SensorChannelDecoder& decoder) {
  const SensorChannelStats& s = decoder.stats();
  EXPECT_EQ(s.datagrams, s.accepted + s.dropped());
}

// Pushes all datagrams; returns the results.
inline std::vector<Push> PushAll(SensorChannelDecoder* decoder,
                                 const std::vector<Datagram>& datagrams) {
  std::vector<Push> results;
  for (const Datagram& d : datagrams) results.push_back(decoder->Push(d));
  return results;
}

}  // namespace sensor_channel_test
}  // namespace vantage
