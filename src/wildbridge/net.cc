#include "wildbridge/net.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/error.h"

namespace doac::wildbridge {
namespace {

bool Resolve(const std::string& host, int port, sockaddr_in* a) {
  *a = sockaddr_in{};
  a->sin_family = AF_INET;
  a->sin_port = htons(static_cast<uint16_t>(port));
  if (host.empty()) {
    a->sin_addr.s_addr = htonl(INADDR_ANY);
    return true;
  }
  if (::inet_pton(AF_INET, host.c_str(), &a->sin_addr) == 1) return true;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* res = nullptr;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res) return false;
  a->sin_addr = reinterpret_cast<const sockaddr_in*>(res->ai_addr)->sin_addr;
  ::freeaddrinfo(res);
  return true;
}

int MsUntil(double deadline) {
  const double ms = (deadline - Monotonic()) * 1000;
  if (ms <= 0) return 0;
  return ms > 1e9 ? 1000000000 : static_cast<int>(ms) + 1;
}

}  // namespace

Address ParseAddress(const std::string& s, int default_port, const std::string& what) {
  Address a;
  const size_t colon = s.rfind(':');
  a.host = s.substr(0, colon);
  a.port = default_port;
  if (colon != std::string::npos) {
    const std::string p = s.substr(colon + 1);
    char* end = nullptr;
    const long v = p.empty() ? -1 : std::strtol(p.c_str(), &end, 10);
    if (p.empty() || *end != '\0' || v < 0 || v > 65535) {
      throw Error(what + ": port \"" + p + "\" is not 0..65535");
    }
    a.port = static_cast<int>(v);
  }
  if (a.host.empty()) throw Error(what + ": no host");
  return a;
}

double Monotonic() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Fd::~Fd() { reset(); }
Fd& Fd::operator=(Fd&& o) noexcept {
  if (this != &o) {
    reset();
    fd_ = o.release();
  }
  return *this;
}
int Fd::release() {
  const int f = fd_;
  fd_ = -1;
  return f;
}
void Fd::reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Fd ConnectTcp(const std::string& host, int port, double timeout_s) {
  const std::string what = "wildbridge " + host + ":" + std::to_string(port);
  sockaddr_in a;
  if (!Resolve(host, port, &a)) throw Error(what + ": cannot resolve host");
  Fd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!fd.valid()) throw Error(what + ": socket: " + std::strerror(errno));
  if (::connect(fd.get(), reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    if (errno != EINPROGRESS) throw Error(what + ": " + std::strerror(errno));
    pollfd p{fd.get(), POLLOUT, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout_s * 1000));
    if (r == 0) throw Error(what + ": no answer within " + std::to_string(timeout_s) + " s");
    int err = 0;
    socklen_t len = sizeof(err);
    ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &err, &len);
    if (r < 0 || err != 0) throw Error(what + ": " + std::strerror(err ? err : errno));
  }
  const int one = 1;
  ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return fd;
}

Fd ListenTcp(const std::string& bind_host, int port, int backlog) {
  const std::string what = "wildbridge: TCP port " + std::to_string(port);
  sockaddr_in a;
  if (!Resolve(bind_host, port, &a)) throw Error(what + ": cannot resolve " + bind_host);
  Fd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd.valid()) throw Error(what + ": socket: " + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(fd.get(), reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 ||
      ::listen(fd.get(), backlog) != 0) {
    throw Error(what + ": " + std::strerror(errno));
  }
  return fd;
}

Fd BindUdp(const std::string& bind_host, int port) {
  const std::string what = "wildbridge: UDP port " + std::to_string(port);
  sockaddr_in a;
  if (!Resolve(bind_host, port, &a)) throw Error(what + ": cannot resolve " + bind_host);
  Fd fd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!fd.valid()) throw Error(what + ": socket: " + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  ::setsockopt(fd.get(), SOL_SOCKET, SO_BROADCAST, &one, sizeof(one));
  if (::bind(fd.get(), reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    throw Error(what + ": " + std::strerror(errno));
  }
  return fd;
}

int LocalPort(int fd) {
  sockaddr_in local{};
  socklen_t len = sizeof(local);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len);
  return ntohs(local.sin_port);
}

bool WaitReadable(int fd, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) > 0;
}

bool SendAll(int fd, const std::string& data, double deadline) {
  size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::send(fd, data.data() + off, data.size() - off, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      off += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return false;
    pollfd p{fd, POLLOUT, 0};
    const int wait = MsUntil(deadline);
    if (wait <= 0 || ::poll(&p, 1, wait) <= 0) return false;
  }
  return true;
}

long ReadSome(int fd, char* buf, size_t max, double deadline) {
  for (;;) {
    const ssize_t n = ::recv(fd, buf, max, MSG_DONTWAIT);
    if (n >= 0) return static_cast<long>(n);
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
    const int wait = MsUntil(deadline);
    if (wait <= 0 || !WaitReadable(fd, wait)) return -1;
  }
}

bool SendTo(int fd, const std::string& host, int port, const std::string& payload) {
  sockaddr_in a;
  if (!Resolve(host, port, &a)) return false;
  return ::sendto(fd, payload.data(), payload.size(), MSG_NOSIGNAL, reinterpret_cast<sockaddr*>(&a),
                  sizeof(a)) == static_cast<ssize_t>(payload.size());
}

bool ReceiveFrom(int fd, int timeout_ms, std::string* payload, std::string* from_host,
                 int* from_port) {
  if (!WaitReadable(fd, timeout_ms)) return false;
  char buf[2048];
  sockaddr_in from{};
  socklen_t len = sizeof(from);
  const ssize_t n =
      ::recvfrom(fd, buf, sizeof(buf), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) return false;
  payload->assign(buf, static_cast<size_t>(n));
  char ip[INET_ADDRSTRLEN] = {0};
  ::inet_ntop(AF_INET, &from.sin_addr, ip, sizeof(ip));
  if (from_host) *from_host = ip;
  if (from_port) *from_port = ntohs(from.sin_port);
  return true;
}

}  // namespace doac::wildbridge
