// The sockets WildBridge runs on: TCP for commands (port 8080) and telemetry
// (8081), UDP for discovery (30000). Plain POSIX sockets with deadlines; every
// blocking call here is bounded by a timeout, because the app's HTTP server
// has none of its own (a worker that gets no reply must not hang doac).
#ifndef DOAC_WILDBRIDGE_NET_H_
#define DOAC_WILDBRIDGE_NET_H_

#include <string>

namespace doac::wildbridge {

// "HOST:PORT" or "HOST" (then `default_port`); "auto" stays a host name.
// Throws doac::Error naming `what` (the flag or URL) for a malformed address.
struct Address {
  std::string host;
  int port = 0;
};
Address ParseAddress(const std::string& s, int default_port, const std::string& what);

// Seconds on the monotonic clock (the same clock in every process).
double Monotonic();

// An owned file descriptor, closed on destruction.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd();
  Fd(Fd&& o) noexcept : fd_(o.release()) {}
  Fd& operator=(Fd&& o) noexcept;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release();
  void reset();

 private:
  int fd_ = -1;
};

// Connects to host:port within `timeout_s`. Throws doac::Error
// ("wildbridge 10.0.0.5:8080: connection refused") on failure.
Fd ConnectTcp(const std::string& host, int port, double timeout_s);
// Listens on bind_host:port (empty host: all interfaces; port 0: any free).
// Throws doac::Error naming the port.
Fd ListenTcp(const std::string& bind_host, int port, int backlog = 16);
// A UDP socket bound to bind_host:port (port 0: any free), broadcast allowed.
Fd BindUdp(const std::string& bind_host, int port);
// The local port of a bound socket.
int LocalPort(int fd);

// Waits up to `timeout_ms` for `fd` to be readable (or to have hung up).
bool WaitReadable(int fd, int timeout_ms);
// Writes all of `data` before `deadline` (Monotonic()); false on error or
// when the deadline passes.
bool SendAll(int fd, const std::string& data, double deadline);
// One read of up to `max` bytes, waiting until `deadline`: > 0 bytes read,
// 0 at EOF, -1 on error or timeout.
long ReadSome(int fd, char* buf, size_t max, double deadline);

// Sends one datagram to host:port; false on error (an unresolvable host
// included).
bool SendTo(int fd, const std::string& host, int port, const std::string& payload);
// Receives one datagram within `timeout_ms`; false on timeout. The sender's
// address in *from_host / *from_port.
bool ReceiveFrom(int fd, int timeout_ms, std::string* payload, std::string* from_host,
                 int* from_port);

}  // namespace doac::wildbridge

#endif  // DOAC_WILDBRIDGE_NET_H_
