// WildBridge's HTTP, both ends, as the app speaks it (wildbridge.md §3):
//
// - The app reads the request line and splits it on single spaces (fewer
//   than three parts: no reply, socket left open), reads header lines up to
//   an empty one looking only at Content-Length (and, in the newer build,
//   X-Safety-Token), then the body with a single read.
// - It always answers `HTTP/1.1 200 OK` with LF-only header lines, a
//   Content-Length and no Connection header, then closes the socket. The
//   status means "parsed and dispatched", never "done".
//
// The client side here sends one request per connection and reads the reply
// to its Content-Length or to EOF, with a deadline on every step.
#ifndef DOAC_WILDBRIDGE_HTTP_H_
#define DOAC_WILDBRIDGE_HTTP_H_

#include <atomic>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace doac::wildbridge {

constexpr size_t kMaxReplyBytes = 1 << 20;  // a reply larger than this is refused

struct HttpReply {
  int status = 0;                                           // 200 from the app, always
  std::vector<std::pair<std::string, std::string>> fields;  // in order, values trimmed
  std::string body;
  // The first field of that name (case-insensitive), or "".
  std::string Field(std::string_view name) const;
};

// Parses a complete reply (status line, header lines ended by LF or CRLF,
// an empty line, the body). `at_eof`: the peer closed, so a body shorter
// than Content-Length is an error rather than "read more". Returns 1 when
// complete, 0 when more bytes are needed, -1 on a malformed reply (*err
// says what).
int ParseHttpReply(std::string_view bytes, bool at_eof, HttpReply* reply, std::string* err);

// The outcome of one request.
struct HttpResult {
  enum Code {
    kOk,         // a reply came (whatever its status)
    kNoConnect,  // refused, unreachable, or no connection within the timeout
    kNoReply,    // connected, but no complete reply within the timeout
    kBadReply,   // not HTTP, or larger than kMaxReplyBytes
  };
  Code code = kOk;
  HttpReply reply;
  std::string error;   // one line; empty when kOk
  double seconds = 0;  // request to reply
  bool ok() const { return code == kOk; }
};

// One request on its own connection: `method path`, the extra header
// fields, a Content-Length for a non-empty body, headers and body in one
// write (the app reads the body with a single read). Waits at most
// `timeout_s` in all.
HttpResult HttpRequest(const std::string& host, int port, const std::string& method,
                       const std::string& path, const std::string& body,
                       const std::vector<std::pair<std::string, std::string>>& fields,
                       double timeout_s);

// ---- The app's side (the emulator) ----

struct AppRequest {
  std::string method;  // case-sensitive, as sent
  std::string uri;     // raw: query string kept, no percent-decoding
  std::string body;
  bool has_token = false;  // an X-Safety-Token field was sent
  std::string token;       // its value
};

enum class AppRead {
  kRequest,  // *req is set: answer it
  kNoReply,  // a request line of fewer than 3 parts: the app returns without a reply
  kClosed,   // EOF, error, or `stop`
};

// Reads one request as the app does (ACT:1920-1944): lines end at LF (a CR
// before it is dropped), only Content-Length (case-insensitive prefix,
// not a number: 0) and X-Safety-Token are looked at, the body is one read
// of at most Content-Length bytes. No read timeout, as in the app; `stop`
// is checked every 100 ms so a server can shut down. A line longer than
// `max_line` bytes ends the connection.
AppRead ReadAppRequest(int fd, const std::atomic<bool>& stop, AppRequest* req,
                       size_t max_line = 64 * 1024);

// The app's reply bytes for `body` (ACT:1948-1957): status 200, LF-only
// header lines, no trailing newline after the body.
std::string AppReply(const std::string& body);

}  // namespace doac::wildbridge

#endif  // DOAC_WILDBRIDGE_HTTP_H_
