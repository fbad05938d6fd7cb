// The head of an HTTP/1.x request (request line and header fields), parsed
// from the bytes a client has sent so far. The operator view's gate reads it
// before any body, so that the token is checked and Hold is answered without
// waiting on the rest of the request.
//
// Only what the gate needs is parsed; anything it does not understand is
// kBad, and the gate answers 400.
#ifndef DOAC_UI_HTTP_HEAD_H_
#define DOAC_UI_HTTP_HEAD_H_

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace doac::ui {

struct HttpHead {
  std::string method;                                       // "GET", "POST", ...
  std::string path;                                         // "/api/hold", percent-encoding kept
  std::string query;                                        // after '?', without it; may be empty
  std::string version;                                      // "HTTP/1.1"
  std::vector<std::pair<std::string, std::string>> fields;  // in order, values trimmed

  // The first field of that name (case-insensitive), or "".
  std::string Field(std::string_view name) const;
  // The first query parameter of that name, percent-decoded, or "".
  std::string QueryParam(std::string_view name) const;
  // True when the client asked for the connection to close after this
  // request (HTTP/1.0 without keep-alive, or "Connection: close").
  bool WantsClose() const;
};

enum class HeadStatus {
  kIncomplete,  // no blank line yet: read more
  kComplete,    // *head and *head_bytes are set
  kTooLarge,    // more than max_bytes without the blank line (431)
  kBad,         // not an HTTP/1.x request head (400)
};

// Parses the head at the start of `bytes` (lines end in CRLF or LF; the head
// ends at the first empty line). On kComplete, *head_bytes is the length of
// the head including its blank line; what follows belongs to the body or the
// next request.
HeadStatus ParseHttpHead(std::string_view bytes, size_t max_bytes, HttpHead* head,
                         size_t* head_bytes);

}  // namespace doac::ui

#endif  // DOAC_UI_HTTP_HEAD_H_
