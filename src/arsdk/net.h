// The sockets of an ARSDK link: a UDP socket for the frames and the TCP
// JSON handshake on the discovery port (libARDiscovery's "connection"):
//
//   controller -> drone  {"controller_type": "computer", "controller_name": "doac",
//                         "d2c_port": 43210}
//   drone -> controller  {"status": 0, "c2d_port": 2233, ...}\0
//
// The controller then receives on its d2c_port and sends to the drone's
// c2d_port (UDP, same host). node-bebop sends d2c_port as a string; both
// forms are accepted.
#ifndef DOAC_ARSDK_NET_H_
#define DOAC_ARSDK_NET_H_

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace doac::arsdk {

// "HOST:PORT", ":PORT" or "HOST" (then `default_port`). Throws doac::Error
// naming `what` (the flag or URL) for a malformed address.
struct HostPort {
  std::string host;  // empty: any / all interfaces
  int port = 0;
};
HostPort ParseHostPort(const std::string& s, int default_port, const std::string& what);

struct Datagram {
  std::vector<uint8_t> bytes;
  std::string host;  // sender, dotted quad
  int port = 0;
};

class UdpSocket {
 public:
  // Binds `port` (0: any free one) on `bind_host` (empty: all interfaces).
  // Throws doac::Error naming the port.
  explicit UdpSocket(int port = 0, const std::string& bind_host = "");
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  int port() const { return port_; }
  int fd() const { return fd_; }
  // Where Send() goes. Throws doac::Error for a host that does not resolve.
  void SetPeer(const std::string& host, int port);
  bool has_peer() const;
  // The peer's address as a dotted quad ("" without a peer).
  std::string peer_host() const;
  // Sends one datagram to the peer; false without a peer or on error. Thread-safe.
  bool Send(const std::vector<uint8_t>& bytes);
  // Waits up to `timeout_ms` for the first datagram, then takes every queued one.
  std::vector<Datagram> Receive(int timeout_ms);

 private:
  int fd_ = -1;
  int port_ = 0;
  mutable std::mutex mu_;
  std::vector<uint8_t> peer_;  // sockaddr_in bytes
};

// The controller's request and the drone's answer.
struct DiscoveryRequest {
  std::string controller_type = "computer";
  std::string controller_name = "doac";
  int d2c_port = 0;
};
struct DiscoveryReply {
  int status = 0;  // 0: accepted
  int c2d_port = 0;
};
std::string EncodeDiscoveryRequest(const DiscoveryRequest& r);
std::string EncodeDiscoveryReply(const DiscoveryReply& r);
// Parse one JSON object (a trailing NUL is allowed). On failure false, with
// the reason in `err`.
bool ParseDiscoveryRequest(const std::string& text, DiscoveryRequest* r, std::string* err);
bool ParseDiscoveryReply(const std::string& text, DiscoveryReply* r, std::string* err);

// Controller side: connects to host:port, sends the request and waits for
// the reply. Throws doac::Error ("anafi 192.168.42.1:44444: ...") when the
// drone cannot be reached, answers nonsense or refuses (status != 0).
DiscoveryReply Discover(const std::string& host, int port, const DiscoveryRequest& req,
                        double timeout_s);

// Drone side: listens on the discovery port and answers every controller
// with `c2d_port`.
class DiscoveryServer {
 public:
  DiscoveryServer(const std::string& bind_host, int port, int c2d_port);  // throws doac::Error
  ~DiscoveryServer();
  DiscoveryServer(const DiscoveryServer&) = delete;
  DiscoveryServer& operator=(const DiscoveryServer&) = delete;

  struct Handshake {
    std::string host;  // the controller's address (its d2c frames go there)
    DiscoveryRequest request;
  };
  // Accepts waiting controllers (waiting up to `timeout_ms` for the first),
  // reads each request (up to `read_timeout_ms`) and answers it. Requests
  // that do not parse get status -1 and are not returned.
  std::vector<Handshake> Poll(int timeout_ms, int read_timeout_ms = 1000);
  int port() const { return port_; }
  int fd() const { return fd_; }
  uint64_t rejected() const { return rejected_; }

 private:
  int fd_ = -1;
  int port_ = 0;
  int c2d_port_;
  uint64_t rejected_ = 0;
};

}  // namespace doac::arsdk

#endif  // DOAC_ARSDK_NET_H_
