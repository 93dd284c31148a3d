#include "runtime/link.h"

#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "core/common/errors.h"

namespace vantage {
namespace {

TEST(LinkUrlTest, ParsesTheThreeForms) {
  LinkAddress a = ParseLinkUrl("udp://127.0.0.1:14580", "--connect");
  EXPECT_EQ(a.kind, LinkAddress::Kind::kUdp);
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 14580);
  a = ParseLinkUrl("udpin://:14540", "--connect");
  EXPECT_EQ(a.kind, LinkAddress::Kind::kUdpIn);
  EXPECT_EQ(a.host, "");
  EXPECT_EQ(a.port, 14540);
  a = ParseLinkUrl("serial:///dev/ttyACM0:921600", "--connect");
  EXPECT_EQ(a.kind, LinkAddress::Kind::kSerial);
  EXPECT_EQ(a.device, "/dev/ttyACM0");
  EXPECT_EQ(a.baud, 921600);
}

TEST(LinkUrlTest, RefusesMalformedUrlsWithTheFix) {
  for (const char* url :
       {"127.0.0.1:14540", "udp://127.0.0.1", "udp://:14540", "udp://h:0", "udp://h:70000",
        "udp://h:12ab", "tcp://h:5760", "serial:///dev/x:", "serial://:57600"}) {
    try {
      ParseLinkUrl(url, "--connect");
      ADD_FAILURE() << url << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--connect"), std::string::npos) << e.what();
    }
  }
}

TEST(LinkTest, RefusesAnUnsupportedBaudRate) {
  EXPECT_THROW(OpenLink(ParseLinkUrl("serial:///dev/null:12345", "--connect"), "--connect"),
               InputError);
}

size_t ReceiveWithin(ByteLink* link, uint8_t* buffer, size_t capacity) {
  for (int i = 0; i < 200; ++i) {
    const size_t n = link->Receive(buffer, capacity);
    if (n > 0) return n;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return 0;
}

TEST(LinkTest, TalksOverLoopbackUdpBothWays) {
  // The listener binds an ephemeral port first, so parallel tests never collide.
  std::unique_ptr<ByteLink> listener;
  int port = 0;
  for (port = 47100; port < 47200 && !listener; ++port) {
    try {
      listener = OpenLink(ParseLinkUrl("udpin://127.0.0.1:" + std::to_string(port), "--connect"),
                          "--connect");
    } catch (const InputError&) {
    }
  }
  ASSERT_TRUE(listener);
  --port;
  uint8_t buffer[64];
  const uint8_t ping[3] = {1, 2, 3};
  EXPECT_FALSE(listener->Send(ping, 3).ok());                // No peer yet.
  EXPECT_EQ(listener->Receive(buffer, sizeof(buffer)), 0u);  // Non-blocking.
  std::unique_ptr<ByteLink> sender =
      OpenLink(ParseLinkUrl("udp://127.0.0.1:" + std::to_string(port), "--connect"), "--connect");
  ASSERT_TRUE(sender->Send(ping, 3).ok());
  ASSERT_EQ(ReceiveWithin(listener.get(), buffer, sizeof(buffer)), 3u);
  EXPECT_EQ(buffer[2], 3);
  const uint8_t pong[2] = {9, 8};
  ASSERT_TRUE(listener->Send(pong, 2).ok());  // Replies to the last sender.
  ASSERT_EQ(ReceiveWithin(sender.get(), buffer, sizeof(buffer)), 2u);
  EXPECT_EQ(buffer[0], 9);
  EXPECT_NE(listener->Describe().find("peer 127.0.0.1:"), std::string::npos);
}

TEST(LinkTest, TalksOverASerialPort) {
  // A pseudo-terminal stands in for the autopilot's serial line.
  int master = -1;
  int slave = -1;
  char name[128] = {0};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  std::unique_ptr<ByteLink> link =
      OpenLink(ParseLinkUrl(std::string("serial://") + name + ":921600", "--connect"), "--connect");
  const uint8_t frame[4] = {0xFD, 0x01, 0x00, 0x7E};
  ASSERT_TRUE(link->Send(frame, 4).ok());
  uint8_t got[16] = {0};
  ssize_t n = 0;
  for (int i = 0; i < 200 && n <= 0; ++i) {
    n = ::read(master, got, sizeof(got));
    if (n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(n, 4);  // Raw mode: no byte translated (0x7E, 0x00 pass through).
  EXPECT_EQ(got[3], 0x7E);
  const uint8_t reply[3] = {0x0A, 0x0D, 0x03};  // Bytes a cooked tty would turn or eat.
  ASSERT_EQ(::write(master, reply, 3), 3);
  uint8_t buffer[16] = {0};
  size_t total = 0;
  for (int i = 0; i < 200 && total < 3; ++i) {
    total += link->Receive(buffer + total, sizeof(buffer) - total);
    if (total < 3) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(total, 3u);
  EXPECT_EQ(buffer[0], 0x0A);
  EXPECT_EQ(buffer[1], 0x0D);
  EXPECT_EQ(buffer[2], 0x03);
  EXPECT_EQ(link->Receive(buffer, sizeof(buffer)), 0u);  // Non-blocking when empty.
  link.reset();
  ::close(slave);
  ::close(master);
}

TEST(LinkTest, SaysWhenASerialPortIsMissing) {
  try {
    OpenLink(ParseLinkUrl("serial:///dev/ttyVANTAGE_NONE:57600", "--connect"), "--connect");
    ADD_FAILURE() << "a missing device was opened";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/dev/ttyVANTAGE_NONE");
    EXPECT_NE(std::string(e.what()).find("cannot open the serial port"), std::string::npos);
  }
}

TEST(LinkTest, SaysWhenAPortIsTaken) {
  std::unique_ptr<ByteLink> first;
  int port = 47300;
  for (; port < 47400 && !first; ++port) {
    try {
      first = OpenLink(ParseLinkUrl("udpin://127.0.0.1:" + std::to_string(port), "--connect"),
                       "--connect");
    } catch (const InputError&) {
    }
  }
  ASSERT_TRUE(first);
  --port;
  // A second listener must fail, naming the port: two programs sharing it would split the
  // autopilot's frames between them.
  try {
    OpenLink(ParseLinkUrl("udpin://127.0.0.1:" + std::to_string(port), "--connect"), "--connect");
    ADD_FAILURE() << "two sockets were let bind port " << port;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(port)), std::string::npos);
  }
}

}  // namespace
}  // namespace vantage
