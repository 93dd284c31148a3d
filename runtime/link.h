#pragma once

// Byte links to the autopilot and the sensors: UDP (send to a peer, or listen for one) and
// serial ports. Non-blocking: the control loop polls them once per tick (docs/onboard.md).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "core/common/status.h"

namespace vantage {

/// Where a link goes, parsed from a URL:
///   udp://HOST:PORT         send to HOST:PORT, receive on the same (ephemeral) socket
///   udpin://[HOST]:PORT     listen on PORT (all interfaces unless HOST); reply to the last
///                           sender (as for PX4 SITL's offboard link)
///   serial:///dev/ttyX:BAUD a serial port, 8N1, raw
struct LinkAddress {
  enum class Kind { kUdp, kUdpIn, kSerial };
  Kind kind = Kind::kUdp;
  std::string host;  ///< Numeric IPv4 address or a host name (udp, udpin).
  int port = 0;
  std::string device;  ///< serial only.
  int baud = 0;        ///< serial only.
  std::string url;     ///< As given, for messages.
};

/// The sensor channel's port that goes with a MAVLink port (vantage-fly listens there unless
/// --sensors says otherwise; vantage sim --sitl sends there): 1000 above it, wrapping below
/// 65536 (14540 gives 15540).
inline int DefaultSensorChannelPort(int mavlink_port) {
  return (mavlink_port > 0 ? mavlink_port : 14540) % 64536 + 1000;
}

/// Parses a link URL. Throws InputError naming the flag (`what`, e.g. "--connect") and the
/// accepted forms when the URL is malformed.
LinkAddress ParseLinkUrl(const std::string& url, const std::string& what);

/// A datagram or byte-stream link. Single-threaded; never blocks.
class ByteLink {
 public:
  virtual ~ByteLink() = default;
  /// Sends bytes (one datagram on UDP). A udpin link with no peer yet drops them and says so.
  virtual Status Send(const uint8_t* data, size_t size) = 0;
  /// Copies at most `capacity` received bytes (one datagram on UDP) into `buffer`. Returns 0
  /// when nothing is waiting.
  virtual size_t Receive(uint8_t* buffer, size_t capacity) = 0;
  /// "udp://127.0.0.1:14540 (local port 40211)" and the like.
  virtual std::string Describe() const = 0;
};

/// Opens the link. Throws InputError (naming `what`) when the address cannot be resolved,
/// bound or opened, with the fix.
std::unique_ptr<ByteLink> OpenLink(const LinkAddress& address, const std::string& what);

}  // namespace vantage
