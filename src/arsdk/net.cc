#include "arsdk/net.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/config.h"
#include "core/error.h"

namespace doac::arsdk {
namespace {

sockaddr_in Resolve(const std::string& host, int port, const std::string& what) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (host.empty()) {
    a.sin_addr.s_addr = htonl(INADDR_ANY);
    return a;
  }
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) == 1) return a;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* res = nullptr;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res) {
    throw Error(what + ": cannot resolve host \"" + host + "\"");
  }
  a.sin_addr = reinterpret_cast<const sockaddr_in*>(res->ai_addr)->sin_addr;
  ::freeaddrinfo(res);
  return a;
}

int BoundPort(int fd) {
  sockaddr_in local{};
  socklen_t len = sizeof(local);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len);
  return ntohs(local.sin_port);
}

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Reads until a complete JSON object has arrived (or NUL, EOF, timeout).
std::string ReadJson(int fd, double timeout_s) {
  std::string text;
  const double deadline = Now() + timeout_s;
  int depth = 0;
  bool started = false, in_string = false, escaped = false;
  while (text.size() < 8192) {
    const int wait = static_cast<int>((deadline - Now()) * 1000);
    if (wait <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, wait) <= 0) break;
    char c;
    const ssize_t n = ::recv(fd, &c, 1, 0);
    if (n <= 0 || c == '\0') break;
    text.push_back(c);
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{') {
      ++depth;
      started = true;
    } else if (c == '}') {
      if (--depth == 0 && started) break;
    }
  }
  return text;
}

bool SendAll(int fd, const std::string& s) {
  size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return false;
    off += static_cast<size_t>(n);
  }
  return true;
}

bool ParseObject(const std::string& text, Json* j, std::string* err) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\0' || t.back() == '\n' || t.back() == '\r')) t.pop_back();
  try {
    *j = Json::parse(t);
  } catch (const std::exception&) {
    *err = "not JSON: \"" + t.substr(0, 80) + "\"";
    return false;
  }
  if (!j->is_object()) {
    *err = "not a JSON object";
    return false;
  }
  return true;
}

// An integer field given as a number or a decimal string.
bool PortField(const Json& j, const char* key, int* out, std::string* err) {
  auto it = j.find(key);
  if (it == j.end()) {
    *err = std::string("no \"") + key + "\"";
    return false;
  }
  long v = -1;
  if (it->is_number_integer()) {
    v = it->get<long>();
  } else if (it->is_string()) {
    const std::string s = it->get<std::string>();
    char* end = nullptr;
    v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end) v = -1;
  }
  if (v < 1 || v > 65535) {
    *err = std::string("\"") + key + "\" is not a port: " + it->dump();
    return false;
  }
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

HostPort ParseHostPort(const std::string& s, int default_port, const std::string& what) {
  HostPort hp;
  const size_t colon = s.rfind(':');
  std::string port;
  if (colon == std::string::npos) {
    hp.host = s;
    hp.port = default_port;
  } else {
    hp.host = s.substr(0, colon);
    port = s.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end || p < 0 || p > 65535) {
      throw Error(what + ": bad port \"" + port + "\" (expected HOST:PORT)");
    }
    hp.port = static_cast<int>(p);
  }
  if (hp.host == "0.0.0.0") hp.host.clear();
  return hp;
}

UdpSocket::UdpSocket(int port, const std::string& bind_host) {
  const std::string what = "udp port " + std::to_string(port);
  const sockaddr_in local = Resolve(bind_host, port, what);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw Error(what + ": socket: " + std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw Error(what + ": bind: " + why);
  }
  port_ = BoundPort(fd_);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSocket::SetPeer(const std::string& host, int port) {
  const sockaddr_in a = Resolve(host, port, host + ":" + std::to_string(port));
  std::lock_guard<std::mutex> lock(mu_);
  const auto* p = reinterpret_cast<const uint8_t*>(&a);
  peer_.assign(p, p + sizeof(a));
}

bool UdpSocket::has_peer() const {
  std::lock_guard<std::mutex> lock(mu_);
  return !peer_.empty();
}

std::string UdpSocket::peer_host() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (peer_.size() < sizeof(sockaddr_in)) return "";
  sockaddr_in a;
  std::memcpy(&a, peer_.data(), sizeof(a));
  char host[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &a.sin_addr, host, sizeof(host));
  return host;
}

bool UdpSocket::Send(const std::vector<uint8_t>& bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  if (peer_.empty()) return false;
  const ssize_t n =
      ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(peer_.data()),
               static_cast<socklen_t>(peer_.size()));
  return n == static_cast<ssize_t>(bytes.size());
}

std::vector<Datagram> UdpSocket::Receive(int timeout_ms) {
  std::vector<Datagram> out;
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return out;
  uint8_t buf[65536];
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const ssize_t n =
        ::recvfrom(fd_, buf, sizeof(buf), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) break;
    Datagram d;
    d.bytes.assign(buf, buf + n);
    char host[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &from.sin_addr, host, sizeof(host));
    d.host = host;
    d.port = ntohs(from.sin_port);
    out.push_back(std::move(d));
  }
  return out;
}

std::string EncodeDiscoveryRequest(const DiscoveryRequest& r) {
  const Json j = {{"controller_type", r.controller_type},
                  {"controller_name", r.controller_name},
                  {"d2c_port", r.d2c_port}};
  return j.dump();
}

std::string EncodeDiscoveryReply(const DiscoveryReply& r) {
  // The fields a Bebop / Anafi answers with; doac's simulator streams no video over ARSDK.
  const Json j = {{"status", r.status},
                  {"c2d_port", r.c2d_port},
                  {"arstream_fragment_size", 65000},
                  {"arstream_fragment_maximum_number", 4},
                  {"arstream_max_ack_interval", -1},
                  {"c2d_update_port", 51},
                  {"c2d_user_port", 21}};
  return j.dump() + std::string(1, '\0');
}

bool ParseDiscoveryRequest(const std::string& text, DiscoveryRequest* r, std::string* err) {
  Json j;
  if (!ParseObject(text, &j, err)) return false;
  if (!PortField(j, "d2c_port", &r->d2c_port, err)) return false;
  if (j.contains("controller_type") && j["controller_type"].is_string()) {
    r->controller_type = j["controller_type"].get<std::string>();
  }
  if (j.contains("controller_name") && j["controller_name"].is_string()) {
    r->controller_name = j["controller_name"].get<std::string>();
  }
  return true;
}

bool ParseDiscoveryReply(const std::string& text, DiscoveryReply* r, std::string* err) {
  Json j;
  if (!ParseObject(text, &j, err)) return false;
  auto st = j.find("status");
  if (st == j.end() || !st->is_number_integer()) {
    *err = "no integer \"status\"";
    return false;
  }
  r->status = st->get<int>();
  if (r->status != 0) return true;  // refused: no port to read
  return PortField(j, "c2d_port", &r->c2d_port, err);
}

DiscoveryReply Discover(const std::string& host, int port, const DiscoveryRequest& req,
                        double timeout_s) {
  const std::string what = "anafi " + host + ":" + std::to_string(port);
  const sockaddr_in a = Resolve(host, port, what);
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw Error(what + ": socket: " + std::strerror(errno));
  // Non-blocking connect so an absent drone costs `timeout_s`, not minutes.
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  if (rc != 0 && errno == EINPROGRESS) {
    pollfd p{fd, POLLOUT, 0};
    rc = ::poll(&p, 1, static_cast<int>(timeout_s * 1000)) == 1 ? 0 : -1;
    int soerr = 0;
    socklen_t len = sizeof(soerr);
    if (rc == 0) ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &soerr, &len);
    if (rc != 0 || soerr != 0) {
      ::close(fd);
      throw Error(what + ": no discovery answer (" +
                  (soerr ? std::strerror(soerr) : std::string("timed out")) +
                  "): is the drone on and this machine on its Wi-Fi?");
    }
  } else if (rc != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw Error(what + ": connect: " + why);
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  if (!SendAll(fd, EncodeDiscoveryRequest(req) + std::string(1, '\0'))) {
    ::close(fd);
    throw Error(what + ": discovery: the drone closed the connection");
  }
  const std::string text = ReadJson(fd, timeout_s);
  ::close(fd);
  DiscoveryReply reply;
  std::string err;
  if (!ParseDiscoveryReply(text, &reply, &err)) throw Error(what + ": discovery reply " + err);
  if (reply.status != 0) {
    throw Error(what + ": the drone refused the connection (status " +
                std::to_string(reply.status) + "; another controller connected?)");
  }
  return reply;
}

DiscoveryServer::DiscoveryServer(const std::string& bind_host, int port, int c2d_port)
    : c2d_port_(c2d_port) {
  const std::string what = "discovery port " + std::to_string(port);
  const sockaddr_in local = Resolve(bind_host, port, what);
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw Error(what + ": socket: " + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0 ||
      ::listen(fd_, 4) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw Error(what + ": " + why);
  }
  port_ = BoundPort(fd_);
}

DiscoveryServer::~DiscoveryServer() {
  if (fd_ >= 0) ::close(fd_);
}

std::vector<DiscoveryServer::Handshake> DiscoveryServer::Poll(int timeout_ms, int read_timeout_ms) {
  std::vector<Handshake> out;
  pollfd p{fd_, POLLIN, 0};
  int wait = timeout_ms;
  while (::poll(&p, 1, wait) == 1) {
    wait = 0;
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const int c = ::accept4(fd_, reinterpret_cast<sockaddr*>(&from), &len, SOCK_CLOEXEC);
    if (c < 0) break;
    const std::string text = ReadJson(c, read_timeout_ms / 1000.0);
    Handshake h;
    std::string err;
    DiscoveryReply reply;
    reply.c2d_port = c2d_port_;
    if (ParseDiscoveryRequest(text, &h.request, &err)) {
      char host[INET_ADDRSTRLEN] = {};
      ::inet_ntop(AF_INET, &from.sin_addr, host, sizeof(host));
      h.host = host;
      SendAll(c, EncodeDiscoveryReply(reply));
      out.push_back(h);
    } else {
      reply.status = -1;
      ++rejected_;
      SendAll(c, EncodeDiscoveryReply(reply));
    }
    ::close(c);
  }
  return out;
}

}  // namespace doac::arsdk
