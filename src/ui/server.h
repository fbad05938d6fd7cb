// The operator's live web view (`doac sim --ui`, `doac fly --ui`). It only
// reads LiveState, so the mission never waits on it.
//
// Connections come in through an HttpGate (ui/http_gate.h): one thread reads
// every request head, checks the token before any body is read, and answers
// Hold and Resume itself, so they are answered even when every worker is busy
// and however many idle, half-sent or slow connections are open. Other
// requests go to cpp-httplib's routes on worker threads.
//
// Every request needs the access token printed at start, as ?token=T, an
// "X-Doac-Token: T" header or "Authorization: Bearer T"; anything else is
// answered 403 and changes nothing. The server binds to loopback unless told
// otherwise, and still requires the token then.
//
//   GET  /                 the page (plain HTML/JS compiled into doac)
//   GET  /api/events       server-sent events: "state" (StateJson) at up to
//                          state_hz while frames arrive, "log" per event
//   GET  /api/frame?after=N  the newest frame newer than N as a JPEG with
//                          overlays (waits up to 2 s; 204 when none came);
//                          header X-Frame-Seq holds its sequence number
//   GET  /api/state, /api/plan, /api/captures, /api/log?after=N   JSON
//   GET  /captures/NAME    a published capture's image
//   POST /api/hold, /api/resume   the operator's hold; answers {"hold": b}
#ifndef DOAC_UI_SERVER_H_
#define DOAC_UI_SERVER_H_

#include <cstdint>
#include <memory>
#include <string>

#include "ui/live_state.h"

namespace doac::ui {

struct LiveServerConfig {
  std::string host = "127.0.0.1";  // loopback unless told otherwise
  int port = 8080;                 // 0: any free port
  std::string token;               // empty: a fresh random one (128 bits, hex)
  double max_video_fps = 10;       // frames encoded per second at most, for all viewers
  int video_width = 960;           // pixels; frames are scaled down to it
  int jpeg_quality = 75;
  double state_hz = 10;       // "state" events per second at most, per viewer
  int threads = 24;           // HTTP worker threads (each open stream holds one; two stay free)
  double head_timeout_s = 5;  // a connection's request head must arrive within this
  int max_per_client = 128;   // connections one address may keep waiting for a head
};

// Parses the --ui value "HOST:PORT", ":PORT" or "PORT" (host 127.0.0.1).
// Throws doac::Error naming `flag` for anything else.
LiveServerConfig ParseUiAddress(const std::string& value, const std::string& flag = "--ui");

// A random 128-bit token as 32 hex digits, from the OS's entropy source.
std::string NewAccessToken();

class LiveServer {
 public:
  // Binds and starts serving `live` on background threads. Throws
  // doac::Error naming the address when it cannot bind.
  LiveServer(const LiveServerConfig& cfg, LiveState* live);
  // Stops serving; open streams end within a second.
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  int port() const;  // the bound port (useful with port 0)
  const std::string& token() const;
  // "http://HOST:PORT/?token=T": what the operator opens.
  std::string url() const;
  // Frames encoded as JPEG so far (at most one per published frame).
  uint64_t frames_encoded() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A page with its shared script and style sheet put inline (the review page
// and the live page load nothing else).
std::string InlineAssets(const std::string& html);
// The live page, as served at "/".
std::string LivePageHtml();

}  // namespace doac::ui

#endif  // DOAC_UI_SERVER_H_
