#include "mavlink/udp.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace doac::mavlink {

UdpUrl ParseUdpUrl(const std::string& url) {
  const std::string scheme = "udp://";
  if (url.rfind(scheme, 0) != 0) throw Error(url + ": expected udp://HOST:PORT or udp://:PORT");
  const std::string rest = url.substr(scheme.size());
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos) throw Error(url + ": missing :PORT");
  UdpUrl u;
  u.host = rest.substr(0, colon);
  const std::string port = rest.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (u.host == "0.0.0.0") u.host.clear();
  // Port 0 (any free port) only makes sense when listening.
  if (port.empty() || *end || p < (u.listen() ? 0 : 1) || p > 65535) {
    throw Error(url + ": bad port \"" + port + "\"");
  }
  u.port = static_cast<int>(p);
  return u;
}

UdpLink::UdpLink(const std::string& url, uint8_t sysid, uint8_t compid)
    : sysid_(sysid), compid_(compid) {
  const UdpUrl u = ParseUdpUrl(url);
  listen_ = u.listen();
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw Error(url + ": socket: " + std::strerror(errno));
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_ANY);
  local.sin_port = htons(u.listen() ? static_cast<uint16_t>(u.port) : 0);
  // No SO_REUSEADDR / SO_REUSEPORT: a port is one process's, so a second
  // doac or ground station cannot take over the vehicle's setpoints.
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof(local)) != 0) {
    const int err = errno;
    ::close(fd_);
    if (err == EADDRINUSE) {
      throw Error(url + ": UDP port " + std::to_string(u.port) +
                  " is already in use (another doac, ground station or autopilot)");
    }
    throw Error(url + ": bind: " + std::strerror(err));
  }
  socklen_t len = sizeof(local);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len);
  local_port_ = ntohs(local.sin_port);
  if (!u.listen()) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* res = nullptr;
    const std::string port = std::to_string(u.port);
    if (::getaddrinfo(u.host.c_str(), port.c_str(), &hints, &res) != 0 || !res) {
      ::close(fd_);
      throw Error(url + ": cannot resolve host \"" + u.host + "\"");
    }
    const auto* a = reinterpret_cast<const uint8_t*>(res->ai_addr);
    peer_.assign(a, a + res->ai_addrlen);
    ::freeaddrinfo(res);
  }
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpLink::has_peer() const {
  std::lock_guard<std::mutex> lock(mu_);
  return !peer_.empty();
}

bool UdpLink::Send(const Message& m) {
  std::lock_guard<std::mutex> lock(mu_);
  if (peer_.empty()) return false;
  const std::vector<uint8_t> bytes = EncodeV2(MakeFrame(m, sysid_, compid_, seq_++));
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(peer_.data()),
                             static_cast<socklen_t>(peer_.size()));
  if (n == static_cast<ssize_t>(bytes.size())) ++sent_;
  return n == static_cast<ssize_t>(bytes.size());
}

std::vector<Received> UdpLink::Poll(int timeout_ms) {
  std::vector<Received> out;
  pollfd pfd{fd_, POLLIN, 0};
  int wait = timeout_ms;
  while (::poll(&pfd, 1, wait) > 0 && (pfd.revents & POLLIN)) {
    uint8_t buf[2048];
    sockaddr_in from{};
    socklen_t flen = sizeof(from);
    const ssize_t n =
        ::recvfrom(fd_, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&from), &flen);
    if (n <= 0) break;
    {
      // Listen mode answers the newest sender (one ground station or vehicle).
      std::lock_guard<std::mutex> lock(mu_);
      if (listen_) {
        const auto* a = reinterpret_cast<const uint8_t*>(&from);
        peer_.assign(a, a + flen);
      }
    }
    std::vector<Frame> frames;
    parser_.Push(buf, static_cast<size_t>(n), &frames);
    for (auto& f : frames) {
      if (auto m = Unpack(f)) out.push_back({std::move(f), std::move(*m)});
    }
    wait = 0;  // drain what is queued, then return
  }
  return out;
}

}  // namespace doac::mavlink
