// The sensor channel's decoder under hostile traffic (formats/sensor_channel.h): reassembly
// under loss, duplication and reordering, bounded tables, and the drop of every kind of bad
// datagram without allocating from its counts.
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

#include "tests/formats/sensor_channel_test_util.h"

namespace vantage {
namespace {

using namespace sensor_channel_test;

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

}  // namespace
}  // namespace vantage
