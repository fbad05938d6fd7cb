// The front door of the operator view: one thread that accepts connections
// and reads every request head itself, so that no client can keep another
// from being answered.
//
// A connection waits in the gate (not on a worker) until its whole head has
// arrived; it is closed when the head takes longer than head_timeout_s, when
// it grows beyond max_head_bytes (431), or when it is not HTTP (400). The
// gate keeps at most max_connections waiting, and at most max_per_client from
// one address: a new connection over either cap closes the oldest waiting one
// (of that address, or of all), so idle or half-sent connections can never
// lock a newcomer out.
//
// A complete head goes to `classify` on the gate's own thread. It either
// answers at once (the token check, Hold and Resume: nothing there blocks) or
// sends the request to a worker, which calls `serve`. A worker holds a
// connection only while it serves a request: between requests a kept-alive
// connection waits in the gate again (for at most keep_alive_s). When
// max_queued requests already wait for a worker the gate answers 503.
#ifndef DOAC_UI_HTTP_GATE_H_
#define DOAC_UI_HTTP_GATE_H_

#include <functional>
#include <memory>
#include <string>

#include "ui/http_head.h"

namespace doac::ui {

struct HttpGateConfig {
  std::string host = "127.0.0.1";
  int port = 0;                   // 0: any free port
  double head_timeout_s = 5;      // from connect to the end of the head
  double keep_alive_s = 2;        // idle time allowed between two requests
  size_t max_head_bytes = 16384;  // request line and fields together
  int max_connections = 512;      // waiting for a head, all clients together
  int max_per_client = 128;       // waiting for a head, one client address
  int workers = 24;               // threads that serve dispatched requests
  int max_queued = 64;            // dispatched requests waiting for a worker
};

// A connection handed to a worker: its socket (non-blocking) and the bytes
// already read from it, which start with the head of the request to serve.
struct GateConnection {
  int fd = -1;
  std::string buffered;  // unread input; what is left stays for the next request
  std::string peer;      // the client's address
};

// What the gate does with a complete head.
struct GateVerdict {
  bool dispatch = false;  // true: to a worker; false: send `reply` and close
  std::string reply;      // a whole HTTP response
  static GateVerdict Reply(int status, const std::string& content_type, const std::string& body);
  static GateVerdict Dispatch() { return GateVerdict{true, ""}; }
};

class HttpGate {
 public:
  // Runs on the gate's thread; must not block.
  using Classify = std::function<GateVerdict(const HttpHead&, const std::string& peer)>;
  // Runs on a worker; serves the one request whose head starts conn->buffered
  // and returns true when the connection may be kept for another request.
  using Serve = std::function<bool(const HttpHead&, GateConnection* conn)>;

  // Binds and starts the gate and its workers. Throws doac::Error (without
  // the address: the caller names it) when it cannot bind.
  HttpGate(const HttpGateConfig& cfg, Classify classify, Serve serve);
  // Closes every connection and joins the threads; requests being served
  // finish first (a stream ends when its producer stops).
  ~HttpGate();
  HttpGate(const HttpGate&) = delete;
  HttpGate& operator=(const HttpGate&) = delete;

  int port() const;
  int listen_fd() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace doac::ui

#endif  // DOAC_UI_HTTP_GATE_H_
