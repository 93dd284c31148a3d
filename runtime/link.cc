#include "runtime/link.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "core/common/errors.h"

namespace vantage {
namespace {

constexpr const char* kForms =
    "use udp://HOST:PORT (send to the autopilot there), udpin://:PORT (listen for it, as for "
    "PX4 SITL) or serial:///dev/ttyX:BAUD";

int ParsePort(const std::string& text, const std::string& url, const std::string& what) {
  if (text.empty() || text.size() > 5 ||
      text.find_first_not_of("0123456789") != std::string::npos) {
    throw InputError("", what + " " + url + ": '" + text + "' is not a port number; " + kForms);
  }
  const int port = std::stoi(text);
  if (port < 1 || port > 65535) {
    throw InputError("", what + " " + url + ": port " + text + " is outside 1-65535");
  }
  return port;
}

sockaddr_in Resolve(const std::string& host, int port, const std::string& what,
                    const std::string& url) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (host.empty()) {
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
    return addr;
  }
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) == 1) return addr;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* result = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &result) != 0 || result == nullptr) {
    throw InputError("", what + " " + url + ": cannot resolve host '" + host +
                             "'; give a numeric address such as 127.0.0.1");
  }
  addr.sin_addr = reinterpret_cast<sockaddr_in*>(result->ai_addr)->sin_addr;
  freeaddrinfo(result);
  return addr;
}

std::string AddressText(const sockaddr_in& addr) {
  char text[INET_ADDRSTRLEN] = {0};
  inet_ntop(AF_INET, &addr.sin_addr, text, sizeof(text));
  return std::string(text) + ":" + std::to_string(ntohs(addr.sin_port));
}

class UdpLink : public ByteLink {
 public:
  UdpLink(const LinkAddress& address, const std::string& what) : address_(address) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw InputError("", what + ": cannot open a UDP socket: " + std::strerror(errno));
    if (address.kind == LinkAddress::Kind::kUdpIn) {
      // No SO_REUSEADDR: on Linux it lets a second UDP socket share the port, and two
      // programs would then split the autopilot's frames between them.
      const sockaddr_in local = Resolve(address.host, address.port, what, address.url);
      if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) {
        const std::string why = std::strerror(errno);
        ::close(fd_);
        throw InputError("", what + " " + address.url + ": cannot listen on port " +
                                 std::to_string(address.port) + ": " + why +
                                 " (is another program using it?)");
      }
    } else {
      peer_ = Resolve(address.host, address.port, what, address.url);
      have_peer_ = true;
      sockaddr_in local{};
      local.sin_family = AF_INET;
      local.sin_addr.s_addr = htonl(INADDR_ANY);
      if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) {
        const std::string why = std::strerror(errno);
        ::close(fd_);
        throw InputError("", what + ": cannot bind a local UDP port: " + why);
      }
    }
  }
  ~UdpLink() override { ::close(fd_); }

  Status Send(const uint8_t* data, size_t size) override {
    if (!have_peer_) return Status::NotFound("no peer has sent anything yet");
    const ssize_t sent =
        ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof(peer_));
    if (sent != static_cast<ssize_t>(size)) {
      return Status(StatusCode::kInternal, std::string("sendto failed: ") + std::strerror(errno));
    }
    return Status::Ok();
  }

  size_t Receive(uint8_t* buffer, size_t capacity) override {
    sockaddr_in from{};
    socklen_t from_size = sizeof(from);
    const ssize_t got =
        ::recvfrom(fd_, buffer, capacity, 0, reinterpret_cast<sockaddr*>(&from), &from_size);
    if (got <= 0) return 0;
    if (address_.kind == LinkAddress::Kind::kUdpIn) {
      peer_ = from;  // Reply to whoever spoke last.
      have_peer_ = true;
    }
    return static_cast<size_t>(got);
  }

  std::string Describe() const override {
    sockaddr_in local{};
    socklen_t size = sizeof(local);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &size);
    std::string text = address_.url + " (local port " + std::to_string(ntohs(local.sin_port));
    if (have_peer_) text += ", peer " + AddressText(peer_);
    return text + ")";
  }

 private:
  LinkAddress address_;
  int fd_ = -1;
  sockaddr_in peer_{};
  bool have_peer_ = false;
};

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    default:
      return 0;
  }
}

class SerialLink : public ByteLink {
 public:
  SerialLink(const LinkAddress& address, const std::string& what) : address_(address) {
    const speed_t speed = BaudConstant(address.baud);
    if (speed == 0) {
      throw InputError("", what + " " + address.url + ": unsupported baud rate " +
                               std::to_string(address.baud) +
                               "; use 57600, 115200, 921600 or another standard rate");
    }
    fd_ = ::open(address.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      throw InputError(address.device,
                       "cannot open the serial port: " + std::string(std::strerror(errno)) +
                           " (is the autopilot connected, and may this user "
                           "open it? the dialout group)");
    }
    termios tio{};
    if (::tcgetattr(fd_, &tio) != 0) {
      ::close(fd_);
      throw InputError(address.device, "not a serial port (tcgetattr failed)");
    }
    ::cfmakeraw(&tio);
    ::cfsetispeed(&tio, speed);
    ::cfsetospeed(&tio, speed);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    ::tcsetattr(fd_, TCSANOW, &tio);
  }
  ~SerialLink() override { ::close(fd_); }

  Status Send(const uint8_t* data, size_t size) override {
    const ssize_t sent = ::write(fd_, data, size);
    if (sent != static_cast<ssize_t>(size)) {
      return Status(StatusCode::kInternal, std::string("serial write failed: ") +
                                               (sent < 0 ? std::strerror(errno) : "short write"));
    }
    return Status::Ok();
  }

  size_t Receive(uint8_t* buffer, size_t capacity) override {
    const ssize_t got = ::read(fd_, buffer, capacity);
    return got > 0 ? static_cast<size_t>(got) : 0;
  }

  std::string Describe() const override { return address_.url; }

 private:
  LinkAddress address_;
  int fd_ = -1;
};

}  // namespace

LinkAddress ParseLinkUrl(const std::string& url, const std::string& what) {
  LinkAddress address;
  address.url = url;
  const size_t scheme_end = url.find("://");
  if (scheme_end == std::string::npos) {
    throw InputError("", what + " '" + url + "' is not a link URL; " + kForms);
  }
  const std::string scheme = url.substr(0, scheme_end);
  const std::string rest = url.substr(scheme_end + 3);
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos) {
    throw InputError("", what + " '" + url + "' has no port or baud rate after ':'; " + kForms);
  }
  if (scheme == "udp" || scheme == "udpin") {
    address.kind = scheme == "udp" ? LinkAddress::Kind::kUdp : LinkAddress::Kind::kUdpIn;
    address.host = rest.substr(0, colon);
    address.port = ParsePort(rest.substr(colon + 1), url, what);
    if (address.kind == LinkAddress::Kind::kUdp && address.host.empty()) {
      throw InputError("", what + " '" + url +
                               "' names no host; udp://HOST:PORT sends to HOST (for example "
                               "udp://127.0.0.1:14580), udpin://:PORT listens");
    }
    return address;
  }
  if (scheme == "serial") {
    address.kind = LinkAddress::Kind::kSerial;
    address.device = rest.substr(0, colon);
    const std::string baud = rest.substr(colon + 1);
    if (address.device.empty() || baud.empty() ||
        baud.find_first_not_of("0123456789") != std::string::npos || baud.size() > 8) {
      throw InputError("", what + " '" + url + "': expected serial:///dev/ttyX:BAUD");
    }
    address.baud = std::stoi(baud);
    return address;
  }
  throw InputError("", what + " '" + url + "': unknown scheme '" + scheme + "'; " + kForms);
}

std::unique_ptr<ByteLink> OpenLink(const LinkAddress& address, const std::string& what) {
  if (address.kind == LinkAddress::Kind::kSerial) {
    return std::make_unique<SerialLink>(address, what);
  }
  return std::make_unique<UdpLink>(address, what);
}

}  // namespace vantage
