// A MAVLink link over a real UDP socket, the way autopilots and ground
// stations use it: "udp://HOST:PORT" sends to a peer (replies come back to
// our ephemeral port), "udp://:PORT" listens and answers whoever spoke last.
#ifndef DOAC_MAVLINK_UDP_H_
#define DOAC_MAVLINK_UDP_H_

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "mavlink/messages.h"
#include "mavlink/wire.h"

namespace doac::mavlink {

struct UdpUrl {
  std::string host;  // empty: listen
  int port = 0;
  bool listen() const { return host.empty(); }
};
// Parses "udp://HOST:PORT" or "udp://:PORT". Throws doac::Error naming the url.
UdpUrl ParseUdpUrl(const std::string& url);

// One received message with its header.
struct Received {
  Frame frame;
  Message msg;
};

class UdpLink {
 public:
  // Opens the socket. Ports are exclusive: a listening port that another
  // socket holds is refused. Throws doac::Error naming the url (and the port
  // when it is in use) when it cannot bind or resolve.
  UdpLink(const std::string& url, uint8_t sysid, uint8_t compid);
  ~UdpLink();
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  // Frames and sends one message (v2, next sequence number). Thread-safe.
  // Returns false when no peer is known yet (listen mode before any packet).
  bool Send(const Message& m);
  // Waits up to `timeout_ms` for datagrams and returns the messages decoded
  // from them (possibly none). Call from one thread.
  std::vector<Received> Poll(int timeout_ms);

  int local_port() const { return local_port_; }
  bool has_peer() const;
  const ParserStats& stats() const { return parser_.stats(); }
  uint64_t sent() const { return sent_; }

 private:
  int fd_ = -1;
  int local_port_ = 0;
  bool listen_ = false;
  uint8_t sysid_, compid_;
  uint8_t seq_ = 0;
  std::atomic<uint64_t> sent_{0};
  mutable std::mutex mu_;      // guards peer_ and seq_
  std::vector<uint8_t> peer_;  // sockaddr_in bytes; empty until known
  Parser parser_;
};

}  // namespace doac::mavlink

#endif  // DOAC_MAVLINK_UDP_H_
