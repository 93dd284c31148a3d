#include "formats/tlog.h"

#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "formats/mavlink.h"

namespace vantage {
namespace {

std::vector<uint8_t> Bytes(const std::string& s) {
  return std::vector<uint8_t>(s.begin(), s.end());
}

TEST(TlogTest, WritesABigEndianMicrosecondStampBeforeEachFrame) {
  std::ostringstream out;
  TlogWriter writer(&out);
  mavlink::Heartbeat hb;
  hb.type = mavlink::kMavTypeOnboardController;
  const std::vector<uint8_t> frame = mavlink::EncodeMessage(hb, 0, 1, 191);
  writer.Write(0x0102030405060708ull, frame);
  const std::vector<uint8_t> bytes = Bytes(out.str());
  ASSERT_EQ(bytes.size(), 8 + frame.size());
  for (int i = 0; i < 8; ++i) EXPECT_EQ(bytes[i], i + 1);
  EXPECT_EQ(std::vector<uint8_t>(bytes.begin() + 8, bytes.end()), frame);
  EXPECT_EQ(writer.frames_written(), 1u);
}

TEST(TlogTest, ParsesWhatItWrote) {
  std::ostringstream out;
  TlogWriter writer(&out);
  mavlink::LocalPositionNed lp;
  lp.x = 1;
  mavlink::CommandAck ack;
  ack.command = mavlink::kMavCmdDoSetMode;
  const std::vector<uint8_t> a = mavlink::EncodeMessage(lp, 5, 1, 1);
  const std::vector<uint8_t> b = mavlink::EncodeMessage(ack, 6, 1, 1);
  writer.Write(20000, a);
  writer.Write(40000, b);
  bool complete = false;
  const std::vector<TlogRecord> records = ParseTlog(Bytes(out.str()), &complete);
  EXPECT_TRUE(complete);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].time_us, 20000u);
  EXPECT_EQ(records[0].frame, a);
  EXPECT_EQ(records[1].time_us, 40000u);
  EXPECT_EQ(records[1].frame, b);
}

TEST(TlogTest, StopsAtATruncatedRecord) {
  std::ostringstream out;
  TlogWriter writer(&out);
  writer.Write(1, mavlink::EncodeMessage(mavlink::Heartbeat{}, 0, 1, 1));
  writer.Write(2, mavlink::EncodeMessage(mavlink::Heartbeat{}, 1, 1, 1));
  std::vector<uint8_t> bytes = Bytes(out.str());
  bytes.resize(bytes.size() - 3);
  bool complete = true;
  EXPECT_EQ(ParseTlog(bytes, &complete).size(), 1u);
  EXPECT_FALSE(complete);
}

}  // namespace
}  // namespace vantage
