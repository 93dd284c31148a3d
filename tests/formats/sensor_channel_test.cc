// The sensor channel's datagrams (formats/sensor_channel.h, docs/onboard.md): round trips,
// reassembly under loss, duplication and reordering, and the drop of every kind of bad
// datagram. The worked example of docs/onboard.md and the fuzz seeds are checked against the
// encoder here, so neither can go stale.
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
namespace {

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
void PutLittleEndian(Datagram* d, size_t at, uint64_t v, size_t n) {
  if (at + n > d->size()) throw std::out_of_range("edit past the end of the datagram");
  for (size_t i = 0; i < n; ++i) d->data()[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
void PutU16(Datagram* d, size_t at, uint16_t v) { PutLittleEndian(d, at, v, 2); }
void PutU32(Datagram* d, size_t at, uint32_t v) { PutLittleEndian(d, at, v, 4); }
void PutF64(Datagram* d, size_t at, double v) {
  uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  PutLittleEndian(d, at, bits, 8);
}
uint32_t GetU32(const Datagram& d, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | d[at + i];
  return v;
}
uint16_t GetU16(const Datagram& d, size_t at) {
  return static_cast<uint16_t>(d[at] | (d[at + 1] << 8));
}

// After an edit: the length field and the CRC made right again, as a lying sender would.
void Reseal(Datagram* d) {
  PutU16(d, kOffDatagramBytes, static_cast<uint16_t>(d->size()));
  const size_t body = d->size() - 4;
  PutU32(d, body, SensorChannelCrc32(d->data(), body));
}

uint32_t FloatBits(float v) {
  uint32_t bits = 0;
  std::memcpy(&bits, &v, 4);
  return bits;
}

// A scan of `n` points with a yawed, translated pose; the points differ in every coordinate.
SensorScan MakeScan(size_t n, double t_s = 3.25) {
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

SensorTracks MakeTracks(size_t n, double t_s = 8.5) {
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
void ExpectSamePoints(const std::vector<Eigen::Vector3f>& a,
                      const std::vector<Eigen::Vector3f>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(FloatBits(a[i][k]), FloatBits(b[i][k])) << "point " << i << " coordinate " << k;
    }
  }
}

void ExpectSameScan(const SensorScan& a, const SensorScan& b) {
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_TRUE(a.T_WS.translation() == b.T_WS.translation());  // f64 on the wire: exact
  EXPECT_LT((a.T_WS.linear() - b.T_WS.linear()).cwiseAbs().maxCoeff(), 1e-15);
  ExpectSamePoints(a.points_S, b.points_S);
}

void ExpectSameTracks(const SensorTracks& a, const SensorTracks& b) {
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
void ExpectBalanced(const SensorChannelDecoder& decoder) {
  const SensorChannelStats& s = decoder.stats();
  EXPECT_EQ(s.datagrams, s.accepted + s.dropped());
}

// Pushes all datagrams; returns the results.
std::vector<Push> PushAll(SensorChannelDecoder* decoder, const std::vector<Datagram>& datagrams) {
  std::vector<Push> results;
  for (const Datagram& d : datagrams) results.push_back(decoder->Push(d));
  return results;
}

TEST(SensorChannelTest, Crc32IsZlibs) {
  const std::string check = "123456789";
  EXPECT_EQ(SensorChannelCrc32(reinterpret_cast<const uint8_t*>(check.data()), check.size()),
            0xCBF43926u);
  EXPECT_EQ(SensorChannelCrc32(nullptr, 0), 0u);
}

TEST(SensorChannelTest, OptionsValidateNamesTheBrokenField) {
  EXPECT_EQ(SensorChannelOptions().Validate(), "");
  const auto broken = [](auto edit) {
    SensorChannelOptions o;
    edit(&o);
    return o.Validate();
  };
  EXPECT_NE(broken([](SensorChannelOptions* o) {
              o->max_datagram_bytes = 255;
            }).find("max_datagram_bytes"),
            std::string::npos);
  EXPECT_NE(broken([](SensorChannelOptions* o) {
              o->max_datagram_bytes = 65508;
            }).find("max_datagram_bytes"),
            std::string::npos);
  EXPECT_NE(broken([](SensorChannelOptions* o) {
              o->max_points_per_scan = 0;
            }).find("max_points_per_scan"),
            std::string::npos);
  EXPECT_NE(broken([](SensorChannelOptions* o) { o->max_tracks = 0; }).find("max_tracks"),
            std::string::npos);
  EXPECT_NE(broken([](SensorChannelOptions* o) {
              o->max_pending_messages = 0;
            }).find("max_pending_messages"),
            std::string::npos);
  EXPECT_NE(broken([](SensorChannelOptions* o) {
              o->max_ready_messages = 65;
            }).find("max_ready_messages"),
            std::string::npos);
  // 10 million points at 13 points per 256-byte datagram need more than 65535 fragments.
  EXPECT_NE(broken([](SensorChannelOptions* o) {
              o->max_datagram_bytes = 256;
              o->max_points_per_scan = 10000000;
            }).find("max_points_per_scan"),
            std::string::npos);
  SensorChannelOptions bad;
  bad.max_pending_messages = 0;
  EXPECT_THROW(SensorChannelDecoder{bad}, std::invalid_argument);
  EXPECT_THROW(EncodeScan(MakeScan(3), 0, bad), std::invalid_argument);
}

TEST(SensorChannelTest, ScanRoundTripInSeveralFragments) {
  const SensorScan scan = MakeScan(500);
  const std::vector<Datagram> datagrams = EncodeScan(scan, 7);
  // 114 points fit in 1472 bytes: 4 full fragments and one of 44 points.
  ASSERT_EQ(datagrams.size(), 5u);
  for (size_t f = 0; f < datagrams.size(); ++f) {
    EXPECT_LE(datagrams[f].size(), 1472u);
    EXPECT_EQ(datagrams[f].size(), 96u + 12u * (f < 4 ? 114u : 44u) + 4u);
  }
  EXPECT_EQ(EncodeScan(scan, 7), datagrams);  // deterministic

  SensorChannelDecoder decoder;
  const std::vector<Push> results = PushAll(&decoder, datagrams);
  EXPECT_EQ(results, (std::vector<Push>{Push::kAccepted, Push::kAccepted, Push::kAccepted,
                                        Push::kAccepted, Push::kCompleted}));
  const std::optional<SensorScan> got = decoder.PopScan();
  ASSERT_TRUE(got.has_value());
  ExpectSameScan(*got, scan);
  EXPECT_FALSE(decoder.PopScan().has_value());
  EXPECT_FALSE(decoder.PopTracks().has_value());
  EXPECT_EQ(decoder.stats().accepted, 5u);
  EXPECT_EQ(decoder.stats().scans_completed, 1u);
  EXPECT_EQ(decoder.pending_messages(), 0u);
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, EveryDatagramFitsTheConfiguredSize) {
  const SensorScan scan = MakeScan(3000);
  for (size_t max_bytes : {256u, 1000u, 1472u, 9000u, 65507u}) {
    SensorChannelOptions options;
    options.max_datagram_bytes = max_bytes;
    const std::vector<Datagram> datagrams = EncodeScan(scan, 1, options);
    const size_t per = (max_bytes - 100) / 12;
    EXPECT_EQ(datagrams.size(), (3000 + per - 1) / per) << max_bytes;
    for (const Datagram& d : datagrams) EXPECT_LE(d.size(), max_bytes);
    SensorChannelDecoder decoder;
    PushAll(&decoder, datagrams);
    const std::optional<SensorScan> got = decoder.PopScan();
    ASSERT_TRUE(got.has_value()) << max_bytes;
    ExpectSameScan(*got, scan);
  }
}

TEST(SensorChannelTest, EmptyScanIsOneDatagram) {
  const SensorScan scan = MakeScan(0);
  const std::vector<Datagram> datagrams = EncodeScan(scan, 3);
  ASSERT_EQ(datagrams.size(), 1u);
  EXPECT_EQ(datagrams[0].size(), 100u);
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(datagrams[0]), Push::kCompleted);
  const std::optional<SensorScan> got = decoder.PopScan();
  ASSERT_TRUE(got.has_value());
  ExpectSameScan(*got, scan);
}

TEST(SensorChannelTest, FragmentsDeliveredReversed) {
  const SensorScan scan = MakeScan(400);
  std::vector<Datagram> datagrams = EncodeScan(scan, 11);
  std::reverse(datagrams.begin(), datagrams.end());
  SensorChannelDecoder decoder;
  const std::vector<Push> results = PushAll(&decoder, datagrams);
  EXPECT_EQ(results.back(), Push::kCompleted);
  EXPECT_EQ(std::count(results.begin(), results.end(), Push::kAccepted), 3);
  const std::optional<SensorScan> got = decoder.PopScan();
  ASSERT_TRUE(got.has_value());
  ExpectSameScan(*got, scan);
}

TEST(SensorChannelTest, FragmentsShuffledAndInterleavedAcrossScans) {
  // Two scans' fragments shuffled together: the newer one always arrives whole; the older one
  // does only if it completed first (else its pending part is discarded when the newer one
  // completes, and its later fragments are stale).
  const SensorScan a = MakeScan(300, 1.0), b = MakeScan(250, 1.1);
  std::vector<Datagram> datagrams = EncodeScan(a, 20);
  const std::vector<Datagram> more = EncodeScan(b, 21);
  datagrams.insert(datagrams.end(), more.begin(), more.end());
  std::mt19937 rng(5);
  std::shuffle(datagrams.begin(), datagrams.end(), rng);
  SensorChannelDecoder decoder;
  PushAll(&decoder, datagrams);
  std::vector<SensorScan> got;
  while (std::optional<SensorScan> s = decoder.PopScan()) got.push_back(std::move(*s));
  ASSERT_FALSE(got.empty());
  ExpectSameScan(got.back(), b);
  if (got.size() == 2) ExpectSameScan(got[0], a);
  EXPECT_EQ(decoder.stats().scans_completed, got.size());
  ExpectBalanced(decoder);

  // One scan shuffled alone, for many orders: always reassembled.
  const std::vector<Datagram> single = EncodeScan(a, 30);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Datagram> order = single;
    std::shuffle(order.begin(), order.end(), rng);
    SensorChannelDecoder d;
    const std::vector<Push> results = PushAll(&d, order);
    EXPECT_EQ(results.back(), Push::kCompleted);
    const std::optional<SensorScan> s = d.PopScan();
    ASSERT_TRUE(s.has_value());
    ExpectSameScan(*s, a);
  }
}

TEST(SensorChannelTest, DuplicatedFragmentsAreIgnored) {
  const SensorScan scan = MakeScan(300);
  const std::vector<Datagram> datagrams = EncodeScan(scan, 4);
  ASSERT_EQ(datagrams.size(), 3u);
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(datagrams[0]), Push::kAccepted);
  EXPECT_EQ(decoder.Push(datagrams[0]), Push::kDuplicate);
  EXPECT_EQ(decoder.Push(datagrams[1]), Push::kAccepted);
  EXPECT_EQ(decoder.Push(datagrams[0]), Push::kDuplicate);
  EXPECT_EQ(decoder.Push(datagrams[2]), Push::kCompleted);
  // Copies arriving after the scan was delivered.
  EXPECT_EQ(decoder.Push(datagrams[1]), Push::kDuplicate);
  EXPECT_EQ(decoder.Push(datagrams[2]), Push::kDuplicate);
  ASSERT_TRUE(decoder.PopScan().has_value());
  EXPECT_FALSE(decoder.PopScan().has_value());  // delivered once
  EXPECT_EQ(decoder.stats().duplicates, 4u);
  EXPECT_EQ(decoder.stats().accepted, 3u);
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, DroppedFragmentLosesThatScanOnly) {
  const std::vector<Datagram> first = EncodeScan(MakeScan(300, 1.0), 1);
  const SensorScan second_scan = MakeScan(300, 1.1);
  const std::vector<Datagram> second = EncodeScan(second_scan, 2);
  SensorChannelDecoder decoder;
  decoder.Push(first[0]);
  decoder.Push(first[2]);  // first[1] is lost
  EXPECT_FALSE(decoder.PopScan().has_value());
  EXPECT_EQ(decoder.pending_messages(), 1u);
  EXPECT_EQ(PushAll(&decoder, second).back(), Push::kCompleted);
  const std::optional<SensorScan> got = decoder.PopScan();
  ASSERT_TRUE(got.has_value());
  ExpectSameScan(*got, second_scan);
  EXPECT_FALSE(decoder.PopScan().has_value());
  // The incomplete scan was discarded when the newer one completed ...
  EXPECT_EQ(decoder.stats().incomplete_dropped, 1u);
  EXPECT_EQ(decoder.pending_messages(), 0u);
  // ... and its missing fragment, arriving late, is stale.
  EXPECT_EQ(decoder.Push(first[1]), Push::kStale);
  EXPECT_FALSE(decoder.PopScan().has_value());
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, ReorderedOlderScanIsStale) {
  const std::vector<Datagram> older = EncodeScan(MakeScan(10, 1.0), 5);
  const std::vector<Datagram> newer = EncodeScan(MakeScan(10, 1.1), 6);
  ASSERT_EQ(older.size(), 1u);
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(newer[0]), Push::kCompleted);
  EXPECT_EQ(decoder.Push(older[0]), Push::kStale);
  std::optional<SensorScan> got = decoder.PopScan();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->t_s, 1.1);
  EXPECT_FALSE(decoder.PopScan().has_value());
  EXPECT_EQ(decoder.stats().stale, 1u);
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, PendingTableIsBounded) {
  SensorChannelOptions options;
  options.max_pending_messages = 4;
  SensorChannelDecoder decoder(options);
  // The first fragment of ten scans, never their second.
  for (uint32_t seq = 10; seq < 20; ++seq) {
    EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(200), seq)[0]), Push::kAccepted);
    EXPECT_LE(decoder.pending_messages(), 4u);
  }
  EXPECT_EQ(decoder.stats().incomplete_dropped, 6u);
  // The table holds 16..19; a fragment older than all of them is stale.
  EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(200), 12)[1]), Push::kStale);
  // Scan 17 completes, which discards 16 as well.
  EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(200), 17)[1]), Push::kCompleted);
  EXPECT_EQ(decoder.pending_messages(), 2u);
  EXPECT_EQ(decoder.stats().incomplete_dropped, 7u);
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, ReadyQueueIsBoundedAndKeepsTheNewest) {
  SensorChannelOptions options;
  options.max_ready_messages = 4;
  SensorChannelDecoder decoder(options);
  for (uint32_t seq = 1; seq <= 6; ++seq) {
    EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(5, seq), seq)[0]), Push::kCompleted);
  }
  EXPECT_EQ(decoder.stats().unread_dropped, 2u);
  for (double t_s = 3; t_s <= 6; ++t_s) {
    const std::optional<SensorScan> got = decoder.PopScan();
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->t_s, t_s);
  }
  EXPECT_FALSE(decoder.PopScan().has_value());
}

TEST(SensorChannelTest, CorruptedByteIsDroppedByTheChecksum) {
  const Datagram good = EncodeScan(MakeScan(20), 9)[0];
  // Every single-bit error anywhere in the datagram is caught; past the magic and the length
  // field it is the CRC that catches it.
  for (size_t at = 0; at < good.size(); ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      Datagram bad = good;
      bad[at] ^= static_cast<uint8_t>(1u << bit);
      SensorChannelDecoder decoder;
      const Push result = decoder.Push(bad);
      ASSERT_TRUE(IsDropped(result)) << "byte " << at << " bit " << bit;
      if (at < 4) {
        EXPECT_EQ(result, Push::kBadMagic);
      } else if (at != kOffDatagramBytes && at != kOffDatagramBytes + 1) {
        EXPECT_EQ(result, Push::kBadChecksum) << "byte " << at;
      }
      EXPECT_FALSE(decoder.PopScan().has_value());
      ExpectBalanced(decoder);
    }
  }
  SensorChannelDecoder decoder;
  Datagram bad = good;
  bad[200] ^= 0xFF;
  EXPECT_EQ(decoder.Push(bad), Push::kBadChecksum);
  EXPECT_EQ(decoder.stats().bad_checksum, 1u);
  EXPECT_EQ(decoder.Push(good), Push::kCompleted);  // the intact copy still gets through
}

TEST(SensorChannelTest, TruncatedDatagramIsDropped) {
  const Datagram good = EncodeScan(MakeScan(20), 9)[0];
  for (size_t size = 0; size < good.size(); ++size) {
    SensorChannelDecoder decoder;
    EXPECT_EQ(decoder.Push(good.data(), size), Push::kTruncated) << size;
    EXPECT_EQ(decoder.stats().truncated, 1u);
  }
  // A datagram longer than it says (trailing bytes) is malformed.
  Datagram longer = good;
  longer.push_back(0);
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(longer), Push::kMalformed);
  // A stated length shorter than any header.
  Datagram tiny(good.begin(), good.begin() + 40);
  PutU16(&tiny, kOffDatagramBytes, 40);
  EXPECT_EQ(decoder.Push(tiny), Push::kTruncated);
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, WrongMagicVersionOrKindIsDropped) {
  const Datagram good = EncodeScan(MakeScan(20), 9)[0];
  SensorChannelDecoder decoder;
  Datagram other = good;
  other[3] = '2';
  Reseal(&other);
  EXPECT_EQ(decoder.Push(other), Push::kBadMagic);
  const std::string text = "hello";
  EXPECT_EQ(decoder.Push(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
            Push::kBadMagic);
  Datagram v2 = good;
  v2[kOffVersion] = 2;
  Reseal(&v2);
  EXPECT_EQ(decoder.Push(v2), Push::kBadVersion);
  Datagram v0 = good;
  v0[kOffVersion] = 0;
  Reseal(&v0);
  EXPECT_EQ(decoder.Push(v0), Push::kBadVersion);
  Datagram kind = good;
  kind[kOffKind] = 3;
  Reseal(&kind);
  EXPECT_EQ(decoder.Push(kind), Push::kMalformed);
  EXPECT_EQ(decoder.stats().bad_magic, 2u);
  EXPECT_EQ(decoder.stats().bad_version, 2u);
  EXPECT_EQ(decoder.stats().malformed, 1u);
  EXPECT_EQ(decoder.stats().accepted, 0u);
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, LyingCountsAreDroppedWithoutAllocating) {
  const std::vector<Datagram> scan = EncodeScan(MakeScan(200), 9);
  ASSERT_EQ(scan.size(), 2u);
  const Datagram& good = scan[0];
  const auto edited = [&](auto edit) {
    Datagram d = good;
    edit(&d);
    Reseal(&d);
    SensorChannelDecoder decoder;
    const Push result = decoder.Push(d);
    EXPECT_FALSE(decoder.PopScan().has_value());
    ExpectBalanced(decoder);
    return result;
  };
  // Four billion points: over the limit, nothing allocated.
  EXPECT_EQ(edited([](Datagram* d) { PutU32(d, kOffItemTotal, 0xFFFFFFFFu); }), Push::kOverLimit);
  EXPECT_EQ(edited([](Datagram* d) { PutU32(d, kOffItemTotal, 200001); }), Push::kOverLimit);
  // This fragment's count disagrees with its own size.
  EXPECT_EQ(edited([](Datagram* d) { PutU32(d, kOffItemCount, 115); }), Push::kMalformed);
  EXPECT_EQ(edited([](Datagram* d) { PutU32(d, kOffItemCount, 0xFFFFFFFFu); }), Push::kMalformed);
  EXPECT_EQ(edited([](Datagram* d) { d->insert(d->end() - 4, 5, 0); }), Push::kMalformed);
  // Fragment index and count.
  EXPECT_EQ(edited([](Datagram* d) { PutU16(d, kOffFragmentCount, 0); }), Push::kMalformed);
  EXPECT_EQ(edited([](Datagram* d) { PutU16(d, kOffFragmentIndex, 2); }), Push::kMalformed);
  // More fragments than points (each fragment must carry at least one).
  EXPECT_EQ(edited([](Datagram* d) { PutU16(d, kOffFragmentCount, 201); }), Push::kMalformed);
  // Points past the end of the scan.
  EXPECT_EQ(edited([](Datagram* d) { PutU32(d, kOffItemOffset, 87); }), Push::kMalformed);
  EXPECT_EQ(edited([](Datagram* d) { PutU32(d, kOffItemOffset, 0xFFFFFFF0u); }), Push::kMalformed);
  // An empty scan in two fragments.
  const Datagram empty = EncodeScan(MakeScan(0), 9)[0];
  Datagram two = empty;
  PutU16(&two, kOffFragmentCount, 2);
  Reseal(&two);
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(two), Push::kMalformed);
  // A scan that says it is empty but carries points (they would be written into nothing).
  Datagram lying_empty = good;
  PutU32(&lying_empty, kOffItemTotal, 0);
  PutU16(&lying_empty, kOffFragmentCount, 1);
  PutU16(&lying_empty, kOffFragmentIndex, 0);
  PutU32(&lying_empty, kOffItemOffset, 0);
  Reseal(&lying_empty);
  EXPECT_EQ(decoder.Push(lying_empty), Push::kMalformed);
  EXPECT_FALSE(decoder.PopScan().has_value());

  // A count that is large but within the limits is held, bounded, and never completes.
  EXPECT_EQ(edited([](Datagram* d) {
              PutU32(d, kOffItemTotal, 200000);
              PutU16(d, kOffFragmentCount, 65535);
            }),
            Push::kAccepted);

  // Fragments that each pass but do not tile the scan (the second overlaps the first).
  Datagram overlap = scan[1];
  PutU32(&overlap, kOffItemOffset, 10);
  Reseal(&overlap);
  EXPECT_EQ(decoder.Push(scan[0]), Push::kAccepted);
  EXPECT_EQ(decoder.Push(overlap), Push::kMalformed);
  EXPECT_EQ(decoder.stats().incomplete_dropped, 1u);
  EXPECT_EQ(decoder.pending_messages(), 0u);
  EXPECT_FALSE(decoder.PopScan().has_value());
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, FragmentsThatDisagreeAreInconsistent) {
  const std::vector<Datagram> scan = EncodeScan(MakeScan(200), 9);
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(scan[0]), Push::kAccepted);
  Datagram moved = scan[1];
  PutF64(&moved, kOffPosition, 13.0);
  Reseal(&moved);
  EXPECT_EQ(decoder.Push(moved), Push::kInconsistent);
  Datagram later = scan[1];
  PutF64(&later, kOffTime, 4.0);
  Reseal(&later);
  EXPECT_EQ(decoder.Push(later), Push::kInconsistent);
  Datagram bigger = scan[1];
  PutU32(&bigger, kOffItemTotal, 201);
  Reseal(&bigger);
  EXPECT_EQ(decoder.Push(bigger), Push::kInconsistent);
  EXPECT_EQ(decoder.Push(scan[1]), Push::kCompleted);
  EXPECT_EQ(decoder.stats().inconsistent, 3u);
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, NonFiniteTimeOrPoseIsRefusedAndDropped) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  SensorScan scan = MakeScan(3);
  scan.t_s = nan;
  EXPECT_THROW(EncodeScan(scan, 1), std::invalid_argument);
  scan = MakeScan(3);
  scan.T_WS.translation().y() = inf;
  EXPECT_THROW(EncodeScan(scan, 1), std::invalid_argument);
  scan = MakeScan(3);
  scan.T_WS.linear()(1, 2) = nan;
  EXPECT_THROW(EncodeScan(scan, 1), std::invalid_argument);
  scan = MakeScan(3);
  scan.T_WS.linear() *= 2.0;  // a scale, not a rotation
  EXPECT_THROW(EncodeScan(scan, 1), std::invalid_argument);
  scan = MakeScan(3);
  scan.T_WS.linear() = Eigen::Vector3d(1, 1, -1).asDiagonal();  // a mirror
  EXPECT_THROW(EncodeScan(scan, 1), std::invalid_argument);
  SensorChannelOptions small;
  small.max_points_per_scan = 2;
  EXPECT_THROW(EncodeScan(MakeScan(3), 1, small), std::invalid_argument);

  const Datagram good = EncodeScan(MakeScan(3), 1)[0];
  const auto edited = [&](size_t at, double v) {
    Datagram d = good;
    PutF64(&d, at, v);
    Reseal(&d);
    SensorChannelDecoder decoder;
    const Push result = decoder.Push(d);
    EXPECT_EQ(decoder.PopScan().has_value(), !IsDropped(result));
    return result;
  };
  EXPECT_EQ(edited(kOffTime, nan), Push::kBadValue);
  EXPECT_EQ(edited(kOffTime, -inf), Push::kBadValue);
  EXPECT_EQ(edited(kOffPosition + 16, inf), Push::kBadValue);
  EXPECT_EQ(edited(kOffQuaternion + 8, nan), Push::kBadValue);
  EXPECT_EQ(edited(kOffQuaternion, 2.0), Push::kBadValue);  // not a unit quaternion
  EXPECT_EQ(edited(kOffTime, -5.0), Push::kCompleted);      // any finite time is fine
}

TEST(SensorChannelTest, NonFinitePointsPassThroughBitForBit) {
  SensorScan scan = MakeScan(4);
  scan.points_S[0].x() = std::numeric_limits<float>::quiet_NaN();
  scan.points_S[1].y() = std::numeric_limits<float>::infinity();
  scan.points_S[2].z() = -std::numeric_limits<float>::infinity();
  uint32_t payload_nan_bits = 0x7FC01234u;  // a NaN with a payload
  std::memcpy(&scan.points_S[3].x(), &payload_nan_bits, 4);
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(EncodeScan(scan, 1)[0]), Push::kCompleted);
  const std::optional<SensorScan> got = decoder.PopScan();
  ASSERT_TRUE(got.has_value());
  ExpectSamePoints(got->points_S, scan.points_S);
}

TEST(SensorChannelTest, SenderRestartWithANewEpoch) {
  SensorChannelOptions first_life, second_life;
  first_life.sender_epoch = 1000;
  second_life.sender_epoch = 2000;
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(5, 1.0), 500, first_life)[0]), Push::kCompleted);
  const std::vector<Datagram> half = EncodeScan(MakeScan(200, 1.1), 501, first_life);
  EXPECT_EQ(decoder.Push(half[0]), Push::kAccepted);
  // Restarted: sequence numbers begin again; without the epoch these would all be stale.
  EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(5, 2.0), 0, second_life)[0]), Push::kCompleted);
  EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(5, 2.1), 1, second_life)[0]), Push::kCompleted);
  EXPECT_EQ(decoder.stats().epoch_changes, 1u);
  EXPECT_EQ(decoder.stats().incomplete_dropped, 1u);  // scan 501 of the first life
  // A straggler of the first life is stale, and does not switch back.
  EXPECT_EQ(decoder.Push(half[1]), Push::kStale);
  EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(5, 2.2), 2, second_life)[0]), Push::kCompleted);
  EXPECT_EQ(decoder.stats().epoch_changes, 1u);
  std::vector<double> times;
  while (std::optional<SensorScan> s = decoder.PopScan()) times.push_back(s->t_s);
  EXPECT_EQ(times, (std::vector<double>{1.0, 2.0, 2.1, 2.2}));
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, TracksRoundTrip) {
  const SensorTracks tracks = MakeTracks(3);
  const std::vector<Datagram> datagrams = EncodeTracks(tracks, 40);
  ASSERT_EQ(datagrams.size(), 1u);
  EXPECT_EQ(datagrams[0].size(), 40u + 3 * 40u + 4u);
  EXPECT_EQ(datagrams[0][kOffKind], 2);
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(datagrams[0]), Push::kCompleted);
  EXPECT_FALSE(decoder.PopScan().has_value());
  const std::optional<SensorTracks> got = decoder.PopTracks();
  ASSERT_TRUE(got.has_value());
  ExpectSameTracks(*got, tracks);
  EXPECT_EQ(decoder.stats().tracks_completed, 1u);

  // Many tracks: 35 per datagram, reassembled in any order.
  const SensorTracks many = MakeTracks(100, 9.0);
  std::vector<Datagram> fragments = EncodeTracks(many, 41);
  ASSERT_EQ(fragments.size(), 3u);
  std::reverse(fragments.begin(), fragments.end());
  EXPECT_EQ(PushAll(&decoder, fragments).back(), Push::kCompleted);
  const std::optional<SensorTracks> got_many = decoder.PopTracks();
  ASSERT_TRUE(got_many.has_value());
  ExpectSameTracks(*got_many, many);

  // No obstacles is a message too.
  const SensorTracks none = MakeTracks(0, 9.5);
  const std::vector<Datagram> empty = EncodeTracks(none, 42);
  ASSERT_EQ(empty.size(), 1u);
  EXPECT_EQ(empty[0].size(), 44u);
  EXPECT_EQ(decoder.Push(empty[0]), Push::kCompleted);
  const std::optional<SensorTracks> got_none = decoder.PopTracks();
  ASSERT_TRUE(got_none.has_value());
  EXPECT_EQ(got_none->t_s, 9.5);
  EXPECT_TRUE(got_none->tracks.empty());

  // Older tracks arriving late are stale.
  EXPECT_EQ(decoder.Push(EncodeTracks(MakeTracks(2), 39)[0]), Push::kStale);
  EXPECT_FALSE(decoder.PopTracks().has_value());
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, BadTracksAreRefusedAndDropped) {
  SensorTracks tracks = MakeTracks(2);
  tracks.tracks[1].velocity_W.x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(EncodeTracks(tracks, 1), std::invalid_argument);
  tracks = MakeTracks(2);
  tracks.tracks[0].half_size_m.z() = -0.1f;
  EXPECT_THROW(EncodeTracks(tracks, 1), std::invalid_argument);
  tracks = MakeTracks(2);
  tracks.t_s = std::numeric_limits<double>::infinity();
  EXPECT_THROW(EncodeTracks(tracks, 1), std::invalid_argument);
  SensorChannelOptions small;
  small.max_tracks = 1;
  EXPECT_THROW(EncodeTracks(MakeTracks(2), 1, small), std::invalid_argument);

  const Datagram good = EncodeTracks(MakeTracks(2), 1)[0];
  SensorChannelDecoder decoder;
  Datagram nan = good;
  PutU32(&nan, 40 + 40 + 4, 0x7FC00000u);  // second track's center x
  Reseal(&nan);
  EXPECT_EQ(decoder.Push(nan), Push::kBadValue);
  Datagram negative = good;
  PutU32(&negative, 40 + 28, FloatBits(-1.0f));  // first track's half size x
  Reseal(&negative);
  EXPECT_EQ(decoder.Push(negative), Push::kBadValue);
  SensorChannelDecoder strict(small);
  EXPECT_EQ(strict.Push(good), Push::kOverLimit);
  EXPECT_EQ(decoder.Push(good), Push::kCompleted);
  ExpectBalanced(decoder);
}

TEST(SensorChannelTest, ScansAndTracksAreSeparateStreams) {
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(EncodeTracks(MakeTracks(1), 1000)[0]), Push::kCompleted);
  // A tracks sequence number says nothing about scans, and a scan epoch nothing about tracks.
  SensorChannelOptions other_epoch;
  other_epoch.sender_epoch = 77;
  EXPECT_EQ(decoder.Push(EncodeScan(MakeScan(3), 1, other_epoch)[0]), Push::kCompleted);
  EXPECT_EQ(decoder.Push(EncodeTracks(MakeTracks(1), 1001)[0]), Push::kCompleted);
  EXPECT_EQ(decoder.stats().epoch_changes, 0u);
  EXPECT_TRUE(decoder.PopScan().has_value());
  EXPECT_TRUE(decoder.PopTracks().has_value());
  EXPECT_TRUE(decoder.PopTracks().has_value());
}

TEST(SensorChannelTest, PushNamesAreSnakeCase) {
  EXPECT_STREQ(SensorChannelPushName(Push::kAccepted), "accepted");
  EXPECT_STREQ(SensorChannelPushName(Push::kBadChecksum), "bad_checksum");
  EXPECT_STREQ(SensorChannelPushName(Push::kInconsistent), "inconsistent");
  EXPECT_FALSE(IsDropped(Push::kCompleted));
  EXPECT_TRUE(IsDropped(Push::kStale));
}

// --- The worked example of docs/onboard.md -------------------------------------------------

// The datagram the page dumps: a two-point scan.
Datagram DocExample() {
  SensorScan scan;
  scan.t_s = 12.5;
  scan.T_WS = Eigen::Translation3d(1.0, 2.0, 0.5) * Eigen::Quaterniond::Identity();
  scan.points_S = {Eigen::Vector3f(1.0f, 0.0f, -0.5f), Eigen::Vector3f(2.5f, -1.0f, 0.25f)};
  SensorChannelOptions options;
  options.sender_epoch = 1;
  const std::vector<Datagram> datagrams = EncodeScan(scan, 42, options);
  EXPECT_EQ(datagrams.size(), 1u);
  return datagrams.at(0);
}

// "0000  56 53 43 48 01 01 78 00  01 00 00 00 2a 00 00 00" lines.
std::string HexDump(const Datagram& d) {
  std::string out;
  char buf[32];
  for (size_t row = 0; row < d.size(); row += 16) {
    std::snprintf(buf, sizeof buf, "%04zx ", row);
    out += buf;
    for (size_t i = row; i < std::min(d.size(), row + 16); ++i) {
      std::snprintf(buf, sizeof buf, i == row + 8 ? "  %02x" : " %02x", d[i]);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

TEST(SensorChannelTest, DocExampleMatchesTheEncoder) {
  const Datagram example = DocExample();
  ASSERT_EQ(example.size(), 124u);
  EXPECT_EQ(GetU16(example, kOffDatagramBytes), 124u);
  EXPECT_EQ(GetU32(example, kOffEpoch), 1u);
  EXPECT_EQ(GetU32(example, kOffSequence), 42u);
  const std::string path = std::string(VANTAGE_SOURCE_DIR) + "/docs/onboard.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string marker = "<!-- sensor_channel_test: example datagram -->\n```text\n";
  const size_t start = page.find(marker);
  ASSERT_NE(start, std::string::npos) << "marker missing in " << path;
  const size_t body = start + marker.size();
  const size_t end = page.find("```", body);
  ASSERT_NE(end, std::string::npos);
  EXPECT_EQ(page.substr(body, end - body), HexDump(example))
      << "docs/onboard.md's example is stale; the encoder writes:\n"
      << HexDump(example);
  // The CRC the page quotes.
  char crc[16];
  std::snprintf(crc, sizeof crc, "0x%08X", GetU32(example, 120));
  EXPECT_NE(page.find(crc), std::string::npos) << crc;
  SensorChannelDecoder decoder;
  EXPECT_EQ(decoder.Push(example), Push::kCompleted);
}

// --- The fuzz seeds (tests/fuzz/corpus/sensor_channel/) ------------------------------------

// The harness's input (tests/fuzz/sensor_channel_fuzz.cc): one configuration byte, then
// datagrams, each after a little-endian u16 whose low 15 bits are its length and whose top bit
// asks the harness to reseal it (length field and CRC).
std::string FuzzInput(uint8_t config, const std::vector<Datagram>& datagrams, bool reseal) {
  std::string out(1, static_cast<char>(config));
  for (const Datagram& d : datagrams) {
    const uint16_t prefix = static_cast<uint16_t>(d.size() | (reseal ? 0x8000u : 0u));
    out += static_cast<char>(prefix & 0xFF);
    out += static_cast<char>(prefix >> 8);
    out.append(d.begin(), d.end());
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> FuzzSeeds() {
  SensorChannelOptions small;
  small.max_datagram_bytes = 256;  // 13 points per fragment
  const std::vector<Datagram> scan = EncodeScan(MakeScan(30, 1.0), 1, small);
  std::vector<Datagram> reversed(scan.rbegin(), scan.rend());
  reversed.push_back(scan[1]);  // a duplicate
  std::vector<Datagram> mixed = EncodeScan(MakeScan(20, 2.0), 2, small);
  const std::vector<Datagram> tracks = EncodeTracks(MakeTracks(8), 5, small);
  mixed.insert(mixed.begin() + 1, tracks.begin(), tracks.end());
  const std::vector<Datagram> older = EncodeScan(MakeScan(4, 0.5), 0, small);
  mixed.insert(mixed.end(), older.begin(), older.end());
  return {
      {"scan_3_fragments", FuzzInput(0x03, scan, false)},
      {"scan_reversed_duplicate", FuzzInput(0x23, reversed, true)},
      {"tracks_2_fragments", FuzzInput(0x00, tracks, true)},
      {"mixed_stale", FuzzInput(0x17, mixed, false)},
      {"example", FuzzInput(0x03, {DocExample()}, false)},
  };
}

TEST(SensorChannelTest, FuzzSeedsAreTheEncodersOutput) {
  const std::filesystem::path dir =
      std::filesystem::path(VANTAGE_SOURCE_DIR) / "tests/fuzz/corpus/sensor_channel";
  // VANTAGE_WRITE_FUZZ_SEEDS=1 writes them (after a format change).
  if (const char* write = std::getenv("VANTAGE_WRITE_FUZZ_SEEDS"); write && *write == '1') {
    std::filesystem::create_directories(dir);
    for (const auto& [name, bytes] : FuzzSeeds()) {
      std::ofstream(dir / name, std::ios::binary) << bytes;
    }
  }
  for (const auto& [name, bytes] : FuzzSeeds()) {
    std::ifstream in(dir / name, std::ios::binary);
    ASSERT_TRUE(in) << (dir / name) << " missing; run with VANTAGE_WRITE_FUZZ_SEEDS=1";
    const std::string stored((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
    EXPECT_EQ(stored, bytes) << name << " is stale; run with VANTAGE_WRITE_FUZZ_SEEDS=1";
  }
}

}  // namespace
}  // namespace vantage
