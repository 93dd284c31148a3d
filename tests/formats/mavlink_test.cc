#include "formats/mavlink.h"

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace vantage::mavlink {
namespace {

std::vector<uint8_t> FromHex(const std::string& hex) {
  std::vector<uint8_t> bytes;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) {
    bytes.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  return bytes;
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

// The reference's test vectors (../shared/reference/mavlink.md), produced by the MAVLink C
// library.
const char* kHeartbeatHex = "fd0900000001bf000000000000001208000403aec6";
const char* kSetpointHex =
    "fd3500000101bf540000e80300000000803f000000400000c0bf000000000000000000000000000000000000000"
    "0000000000000003f00000000f809010101c02d";
const char* kLocalPositionHex = "fd140000020101200000d00700000000803f000000400000c0bfcdcccc3d2afb";

std::vector<Frame> ParseAll(FrameParser* parser) {
  std::vector<Frame> frames;
  Frame frame;
  while (parser->Next(&frame)) frames.push_back(frame);
  return frames;
}

std::vector<Frame> ParseAll(const std::vector<uint8_t>& bytes) {
  FrameParser parser;
  parser.Push(bytes.data(), bytes.size());
  return ParseAll(&parser);
}

TEST(MavlinkCrcTest, MatchesTheCheckValueOfCrc16Mcrf4xx) {
  const std::string check = "123456789";
  EXPECT_EQ(Crc16(reinterpret_cast<const uint8_t*>(check.data()), check.size()), 0x6F91);
}

TEST(MavlinkEncodeTest, ReproducesTheHeartbeatVector) {
  Heartbeat hb;
  hb.type = kMavTypeOnboardController;
  hb.autopilot = kMavAutopilotInvalid;
  hb.system_status = kMavStateActive;
  EXPECT_EQ(ToHex(EncodeMessage(hb, 0, 1, kMavCompIdOnboardComputer)), kHeartbeatHex);
}

TEST(MavlinkEncodeTest, ReproducesTheSetpointVector) {
  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 1000;
  sp.target_system = 1;
  sp.target_component = 1;
  sp.coordinate_frame = kMavFrameLocalNed;
  sp.type_mask = kTypeMaskPositionYaw;
  sp.x = 1;
  sp.y = 2;
  sp.z = -1.5f;
  sp.yaw = 0.5f;
  EXPECT_EQ(ToHex(EncodeMessage(sp, 1, 1, kMavCompIdOnboardComputer)), kSetpointHex);
}

TEST(MavlinkEncodeTest, TrimsTrailingZerosAsTheLocalPositionVectorShows) {
  LocalPositionNed lp;
  lp.time_boot_ms = 2000;
  lp.x = 1;
  lp.y = 2;
  lp.z = -1.5f;
  lp.vx = 0.1f;
  const std::vector<uint8_t> frame = EncodeMessage(lp, 2, 1, 1);
  EXPECT_EQ(ToHex(frame), kLocalPositionHex);
  EXPECT_EQ(frame[1], 20);  // 28 bytes, the last two floats zero.
}

TEST(MavlinkEncodeTest, KeepsOneByteOfAnAllZeroPayload) {
  const std::vector<uint8_t> frame = EncodeMessage(Heartbeat{0, 0, 0, 0, 0, 0}, 7, 1, 1);
  EXPECT_EQ(frame[1], 1);
  EXPECT_EQ(frame.size(), kHeaderBytes + 1 + kChecksumBytes);
  const std::vector<Frame> frames = ParseAll(frame);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].verified);
}

TEST(MavlinkParseTest, DecodesAnEmptyPayloadAsZeros) {
  // LEN 0: what node-mavlink sends for an all-zero HEARTBEAT (found by the fuzz harness, whose
  // UBSan build flagged the copy from an empty payload).
  std::vector<uint8_t> frame = {0xFD, 0, 0, 0, 9, 1, 191, 0, 0, 0};
  uint16_t crc = Crc16(frame.data() + 1, kHeaderBytes - 1);
  crc = CrcAccumulate(50, crc);
  frame.push_back(static_cast<uint8_t>(crc & 0xFF));
  frame.push_back(static_cast<uint8_t>(crc >> 8));
  const std::vector<Frame> frames = ParseAll(frame);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].payload.empty());
  const auto hb = DecodeAs<Heartbeat>(frames[0]);
  ASSERT_TRUE(hb.has_value());
  EXPECT_EQ(hb->type, 0);
  EXPECT_EQ(hb->mavlink_version, 0);
}

TEST(MavlinkEncodeTest, RefusesAMessageWithoutKnownCrcExtra) {
  EXPECT_THROW(EncodeFrame(30, std::vector<uint8_t>(28, 1), 0, 1, 1), std::invalid_argument);
}

TEST(MavlinkParseTest, DecodesTheVectors) {
  std::vector<uint8_t> bytes = FromHex(kHeartbeatHex);
  const std::vector<uint8_t> sp = FromHex(kSetpointHex);
  const std::vector<uint8_t> lp = FromHex(kLocalPositionHex);
  bytes.insert(bytes.end(), sp.begin(), sp.end());
  bytes.insert(bytes.end(), lp.begin(), lp.end());
  const std::vector<Frame> frames = ParseAll(bytes);
  ASSERT_EQ(frames.size(), 3u);
  const auto hb = DecodeAs<Heartbeat>(frames[0]);
  ASSERT_TRUE(hb.has_value());
  EXPECT_EQ(hb->type, 18);
  EXPECT_EQ(hb->autopilot, 8);
  EXPECT_EQ(hb->system_status, 4);
  EXPECT_EQ(hb->mavlink_version, 3);
  EXPECT_EQ(frames[0].component_id, 191);
  const auto setpoint = DecodeAs<SetPositionTargetLocalNed>(frames[1]);
  ASSERT_TRUE(setpoint.has_value());
  EXPECT_EQ(setpoint->time_boot_ms, 1000u);
  EXPECT_FLOAT_EQ(setpoint->z, -1.5f);
  EXPECT_FLOAT_EQ(setpoint->yaw, 0.5f);
  EXPECT_EQ(setpoint->type_mask, 0x09F8);
  EXPECT_EQ(setpoint->coordinate_frame, 1);
  EXPECT_EQ(frames[1].sequence, 1);
  // The trimmed payload is zero-extended: vy and vz decode as 0.
  const auto local = DecodeAs<LocalPositionNed>(frames[2]);
  ASSERT_TRUE(local.has_value());
  EXPECT_EQ(frames[2].payload.size(), 20u);
  EXPECT_FLOAT_EQ(local->vx, 0.1f);
  EXPECT_EQ(local->vy, 0.0f);
  EXPECT_EQ(local->vz, 0.0f);
  EXPECT_FALSE(DecodeAs<Heartbeat>(frames[2]).has_value());  // Wrong message.
  for (const Frame& f : frames) EXPECT_TRUE(f.verified);
}

TEST(MavlinkParseTest, FindsFramesAmongGarbageAndAcrossSplitPushes) {
  std::vector<uint8_t> bytes = {0x00, 0x55, 0xFD, 0x02};  // Garbage, with a false STX.
  const std::vector<uint8_t> hb = FromHex(kHeartbeatHex);
  const std::vector<uint8_t> lp = FromHex(kLocalPositionHex);
  bytes.insert(bytes.end(), hb.begin(), hb.end());
  bytes.insert(bytes.end(), {0x13, 0x37});
  bytes.insert(bytes.end(), lp.begin(), lp.end());
  // One byte per push, as a slow serial line delivers them.
  FrameParser parser;
  std::vector<Frame> frames;
  for (uint8_t b : bytes) {
    parser.Push(&b, 1);
    for (const Frame& f : ParseAll(&parser)) frames.push_back(f);
  }
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].message_id, Heartbeat::kId);
  EXPECT_EQ(frames[1].message_id, LocalPositionNed::kId);
  EXPECT_EQ(frames[0].raw, hb);
  EXPECT_GE(parser.stats().garbage_bytes, 4u);
}

TEST(MavlinkParseTest, DropsABadChecksumAndKeepsTheNextFrame) {
  std::vector<uint8_t> bad = FromHex(kSetpointHex);
  bad[20] ^= 0x40;  // A flipped payload bit.
  std::vector<uint8_t> bytes = bad;
  const std::vector<uint8_t> hb = FromHex(kHeartbeatHex);
  bytes.insert(bytes.end(), hb.begin(), hb.end());
  FrameParser parser;
  parser.Push(bytes.data(), bytes.size());
  const std::vector<Frame> frames = ParseAll(&parser);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].message_id, Heartbeat::kId);
  EXPECT_EQ(parser.stats().bad_checksum, 1u);
}

TEST(MavlinkParseTest, DropsUnknownIncompatibilityFlags) {
  std::vector<uint8_t> odd = FromHex(kHeartbeatHex);
  odd[2] = 0x02;
  std::vector<uint8_t> bytes = odd;
  const std::vector<uint8_t> lp = FromHex(kLocalPositionHex);
  bytes.insert(bytes.end(), lp.begin(), lp.end());
  FrameParser parser;
  parser.Push(bytes.data(), bytes.size());
  const std::vector<Frame> frames = ParseAll(&parser);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].message_id, LocalPositionNed::kId);
  EXPECT_EQ(parser.stats().unknown_incompat, 1u);
}

TEST(MavlinkParseTest, SkipsVersionOneFrames) {
  // A v1 HEARTBEAT: FE LEN SEQ SYS COMP MSGID(1 byte) PAYLOAD(9) CRC(2).
  std::vector<uint8_t> bytes = {0xFE, 9, 0, 1, 1, 0, 0, 0, 0, 0, 2, 3, 0, 4, 3, 0x12, 0x34};
  const std::vector<uint8_t> hb = FromHex(kHeartbeatHex);
  bytes.insert(bytes.end(), hb.begin(), hb.end());
  FrameParser parser;
  parser.Push(bytes.data(), bytes.size());
  const std::vector<Frame> frames = ParseAll(&parser);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].component_id, 191);
  EXPECT_EQ(parser.stats().v1_frames, 1u);
}

TEST(MavlinkParseTest, AcceptsASignedFrameAndConsumesItsSignature) {
  // Sign flag set: the CRC does not cover the flags' meaning, only their byte, so re-encode.
  std::vector<uint8_t> frame = FromHex(kHeartbeatHex);
  frame[2] = kIncompatSigned;
  uint16_t crc = Crc16(frame.data() + 1, kHeaderBytes - 1 + frame[1]);
  crc = CrcAccumulate(50, crc);
  frame[kHeaderBytes + frame[1]] = static_cast<uint8_t>(crc & 0xFF);
  frame[kHeaderBytes + frame[1] + 1] = static_cast<uint8_t>(crc >> 8);
  for (int i = 0; i < 13; ++i) frame.push_back(static_cast<uint8_t>(0xA0 + i));
  const std::vector<uint8_t> lp = FromHex(kLocalPositionHex);
  std::vector<uint8_t> bytes = frame;
  bytes.insert(bytes.end(), lp.begin(), lp.end());
  const std::vector<Frame> frames = ParseAll(bytes);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(frames[0].verified);
  EXPECT_EQ(frames[0].raw.size(), frame.size());
  EXPECT_EQ(frames[1].message_id, LocalPositionNed::kId);
}

TEST(MavlinkParseTest, PassesUnknownMessagesThroughUnverified) {
  // ATTITUDE (30), which Vantage does not decode: its CRC cannot be checked without CRC_EXTRA.
  std::vector<uint8_t> frame = {0xFD, 4, 0, 0, 9, 1, 1, 30, 0, 0, 1, 2, 3, 4, 0xAA, 0xBB};
  const std::vector<uint8_t> hb = FromHex(kHeartbeatHex);
  frame.insert(frame.end(), hb.begin(), hb.end());
  FrameParser parser;
  parser.Push(frame.data(), frame.size());
  const std::vector<Frame> frames = ParseAll(&parser);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_FALSE(frames[0].verified);
  EXPECT_EQ(frames[0].message_id, 30u);
  EXPECT_EQ(parser.stats().unknown_messages, 1u);
  EXPECT_TRUE(frames[1].verified);
}

TEST(MavlinkParseTest, IgnoresExtensionBytesItDoesNotKnow) {
  // A COMMAND_ACK with all its extensions plus two bytes of a future extension.
  CommandAck ack;
  ack.command = kMavCmdComponentArmDisarm;
  ack.result = kMavResultDenied;
  ack.progress = 7;
  ack.result_param2 = -3;
  ack.target_system = 1;
  ack.target_component = 191;
  std::vector<uint8_t> payload = EncodePayload(ack);
  ASSERT_EQ(payload.size(), 10u);
  payload.push_back(0x42);
  payload.push_back(0x43);
  const std::vector<Frame> frames = ParseAll(EncodeFrame(CommandAck::kId, payload, 3, 1, 1));
  ASSERT_EQ(frames.size(), 1u);
  const auto decoded = DecodeAs<CommandAck>(frames[0]);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(decoded->command, kMavCmdComponentArmDisarm);
  EXPECT_EQ(decoded->result, kMavResultDenied);
  EXPECT_EQ(decoded->progress, 7);
  EXPECT_EQ(decoded->result_param2, -3);
  EXPECT_EQ(decoded->target_component, 191);
}

TEST(MavlinkParseTest, ReadsAnAckWithoutExtensionsAsZeros) {
  const std::vector<uint8_t> frame =
      EncodeFrame(CommandAck::kId, {0xB0, 0x00, 0x00}, 0, 1, 1);  // DO_SET_MODE accepted.
  const auto ack = DecodeAs<CommandAck>(ParseAll(frame).at(0));
  ASSERT_TRUE(ack.has_value());
  EXPECT_EQ(ack->command, kMavCmdDoSetMode);
  EXPECT_EQ(ack->result, kMavResultAccepted);
  EXPECT_EQ(ack->target_system, 0);
}

TEST(MavlinkParseTest, WaitsForTheRestOfAFrameSplitAcrossDatagrams) {
  const std::vector<uint8_t> sp = FromHex(kSetpointHex);
  FrameParser parser;
  parser.Push(sp.data(), 30);
  Frame frame;
  EXPECT_FALSE(parser.Next(&frame));
  parser.Push(sp.data() + 30, sp.size() - 30);
  ASSERT_TRUE(parser.Next(&frame));
  EXPECT_EQ(frame.raw, sp);
}

TEST(MavlinkRoundTripTest, EveryMessageSurvivesEncodeAndParse) {
  CommandLong cmd;
  cmd.param = {1, 6, 0, 0, 0, 0, 0.25f};
  cmd.command = kMavCmdDoSetMode;
  cmd.target_system = 1;
  cmd.target_component = 1;
  cmd.confirmation = 2;
  PositionTargetLocalNed target;
  target.time_boot_ms = 77;
  target.x = 3;
  target.yaw_rate = -0.5f;
  target.type_mask = 0x0800;
  target.coordinate_frame = 1;
  Odometry odom;
  odom.time_usec = 123456789012ull;
  odom.x = 1.5f;
  odom.q = {0.7071f, 0, 0, 0.7071f};
  odom.vz = -0.2f;
  odom.pose_covariance[20] = 0.01f;
  odom.velocity_covariance[0] = 0.02f;
  odom.frame_id = 1;
  odom.child_frame_id = 12;
  odom.reset_counter = 4;
  odom.estimator_type = 3;
  odom.quality = -1;
  std::vector<uint8_t> bytes = EncodeMessage(cmd, 0, 1, 191);
  for (const std::vector<uint8_t>& f :
       {EncodeMessage(target, 1, 1, 1), EncodeMessage(odom, 2, 1, 1)}) {
    bytes.insert(bytes.end(), f.begin(), f.end());
  }
  const std::vector<Frame> frames = ParseAll(bytes);
  ASSERT_EQ(frames.size(), 3u);
  const auto c = DecodeAs<CommandLong>(frames[0]);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->param, cmd.param);
  EXPECT_EQ(c->command, cmd.command);
  EXPECT_EQ(c->confirmation, 2);
  const auto t = DecodeAs<PositionTargetLocalNed>(frames[1]);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->time_boot_ms, 77u);
  EXPECT_FLOAT_EQ(t->x, 3);
  EXPECT_FLOAT_EQ(t->yaw_rate, -0.5f);
  EXPECT_EQ(t->type_mask, 0x0800);
  EXPECT_EQ(t->coordinate_frame, 1);
  const auto o = DecodeAs<Odometry>(frames[2]);
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(frames[2].payload.size(), 233u);  // The last extension (quality) is non-zero.
  EXPECT_EQ(o->time_usec, odom.time_usec);
  EXPECT_EQ(o->q, odom.q);
  EXPECT_EQ(o->pose_covariance, odom.pose_covariance);
  EXPECT_EQ(o->velocity_covariance, odom.velocity_covariance);
  EXPECT_EQ(o->child_frame_id, 12);
  EXPECT_EQ(o->reset_counter, 4);
  EXPECT_EQ(o->estimator_type, 3);
  EXPECT_EQ(o->quality, -1);
}

TEST(MavlinkStatusTextTest, SurvivesEncodeAndParseWithItsExtensions) {
  StatusText m;
  m.severity = kMavSeverityWarning;
  const std::string text = "vantage: viewpoint 12 skipped: leg timed out";
  std::copy(text.begin(), text.end(), m.text.begin());
  m.id = 513;
  m.chunk_seq = 2;
  const std::vector<Frame> frames = ParseAll(EncodeMessage(m, 7, 1, 191));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].verified);
  EXPECT_EQ(frames[0].payload.size(), 54u);  // chunk_seq, the last extension, is non-zero.
  const auto got = DecodeAs<StatusText>(frames[0]);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->severity, kMavSeverityWarning);
  EXPECT_EQ(got->text, m.text);
  EXPECT_EQ(got->id, 513);
  EXPECT_EQ(got->chunk_seq, 2);
}

// Puts chunks together; returns every completed text.
std::vector<std::string> Assemble(const std::vector<StatusText>& messages,
                                  StatusTextAssembler* assembler) {
  std::vector<std::string> texts;
  for (const StatusText& m : messages) {
    std::string text;
    uint8_t severity = 0;
    if (assembler->Add(m, &text, &severity)) texts.push_back(text);
  }
  return texts;
}

TEST(MavlinkStatusTextTest, ChunksLongTextsAndPutsThemTogetherAgain) {
  const std::string short_text = "vantage: viewpoint 3 visited";
  const std::vector<StatusText> one = StatusTextChunks(kMavSeverityInfo, short_text, 9);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].id, 0);  // Fits: no chunking.
  std::string long_text;
  for (int i = 0; i < 12; ++i) long_text += "0123456789";  // 120 bytes: 50 + 50 + 20.
  const std::vector<StatusText> three = StatusTextChunks(kMavSeverityWarning, long_text, 9);
  ASSERT_EQ(three.size(), 3u);
  for (size_t i = 0; i < three.size(); ++i) {
    EXPECT_EQ(three[i].id, 9);
    EXPECT_EQ(three[i].chunk_seq, i);
    EXPECT_EQ(three[i].severity, kMavSeverityWarning);
  }
  // Exactly two chunks' worth: an empty third chunk says where it ends.
  const std::vector<StatusText> exact =
      StatusTextChunks(kMavSeverityInfo, long_text.substr(0, 100), 4);
  ASSERT_EQ(exact.size(), 3u);
  EXPECT_EQ(exact[2].text[0], '\0');
  // Longer than kMaxStatusTextBytes: cut there.
  const std::vector<StatusText> cut =
      StatusTextChunks(kMavSeverityInfo, long_text + long_text + long_text, 5);
  StatusTextAssembler assembler;
  EXPECT_EQ(
      Assemble(cut, &assembler),
      std::vector<std::string>{(long_text + long_text + long_text).substr(0, kMaxStatusTextBytes)});
  EXPECT_EQ(Assemble(one, &assembler), std::vector<std::string>{short_text});
  EXPECT_EQ(Assemble(three, &assembler), std::vector<std::string>{long_text});
  EXPECT_EQ(Assemble(exact, &assembler), std::vector<std::string>{long_text.substr(0, 100)});
  EXPECT_EQ(assembler.dropped(), 0);
}

TEST(MavlinkStatusTextTest, DropsATextWhoseChunksWereLost) {
  std::string long_text;
  for (int i = 0; i < 12; ++i) long_text += "abcdefghij";
  std::vector<StatusText> first = StatusTextChunks(kMavSeverityInfo, long_text, 1);
  const std::vector<StatusText> second = StatusTextChunks(kMavSeverityInfo, long_text, 2);
  StatusTextAssembler assembler;
  // The middle chunk of the first text is lost, then the second text comes whole.
  first.erase(first.begin() + 1);
  std::vector<StatusText> stream = first;
  stream.insert(stream.end(), second.begin(), second.end());
  EXPECT_EQ(Assemble(stream, &assembler), std::vector<std::string>{long_text});
  EXPECT_EQ(assembler.dropped(), 2);  // The first text, and its orphaned last chunk.
  // A text whose first chunk is lost is dropped too.
  EXPECT_TRUE(Assemble({second.begin() + 1, second.end()}, &assembler).empty());
}

TEST(MavlinkPx4ModeTest, ReadsMainAndSubModeFromCustomMode) {
  const uint32_t offboard = static_cast<uint32_t>(kPx4MainModeOffboard) << 16;
  EXPECT_EQ(Px4MainMode(offboard), kPx4MainModeOffboard);
  const uint32_t land = (static_cast<uint32_t>(kPx4SubModeAutoLand) << 24) |
                        (static_cast<uint32_t>(kPx4MainModeAutoLand) << 16);
  EXPECT_EQ(Px4MainMode(land), 4);
  EXPECT_EQ(Px4SubMode(land), 6);
}

}  // namespace
}  // namespace vantage::mavlink
