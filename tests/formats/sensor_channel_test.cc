// The sensor channel's datagrams (formats/sensor_channel.h, docs/onboard.md): round trips,
// options, the checksum, the worked example of docs/onboard.md and the fuzz seeds, checked
// against the encoder here so that neither can go stale. What the decoder refuses or survives
// (loss, duplication, reordering, bad datagrams) is in sensor_channel_decoder_test.cc.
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
