// doac's side of a WildBridge app: commands over HTTP and the telemetry
// stream over TCP.
//
//   Client app({"10.0.0.5"});
//   AppInfo info = app.Probe();              // throws for a host that is not WildBridge
//   CommandResult r = app.Post(app.routes().takeoff);
//   if (r.code == CommandResult::kDispatched) ...  // dispatched, not done: watch telemetry
//
//   TelemetryLink tel({"10.0.0.5", 8081});   // connects and reconnects by itself
//   TelemetrySample s = tel.Newest();
#ifndef DOAC_WILDBRIDGE_CLIENT_H_
#define DOAC_WILDBRIDGE_CLIENT_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "core/config.h"
#include "wildbridge/discovery.h"
#include "wildbridge/routes.h"
#include "wildbridge/sticks.h"
#include "wildbridge/telemetry.h"

namespace doac::wildbridge {

struct ClientConfig {
  std::string host;
  int http_port = kHttpPort;
  double timeout_s = 1.0;    // per request: connect, send, reply
  std::string safety_token;  // sent as X-Safety-Token where the build has it ("": none)
};

// What the probe found.
struct AppInfo {
  AppBuild build = AppBuild::kMay2026;
  std::string drone_name;
  int telemetry_port = kTelemetryPort;  // from GET /config
  Json config;                          // the /config object
};

// The outcome of one command. A reply is "parsed and dispatched" at best.
struct CommandResult {
  enum Code {
    kDispatched,  // the app parsed it and handed it on
    kRejected,    // REJECTED: manual override, or another computer's safety authority
    kInvalid,     // Invalid input
    kError,       // Error processing request
    kNotFound,    // this build has no such route
    kNoAnswer,    // no connection, no reply in time, or not an HTTP reply
  };
  Code code = kDispatched;
  std::string text;  // the reply body, or what went wrong
  double seconds = 0;
  bool ok() const { return code == kDispatched; }
  // "dispatched", "rejected", ...
  const char* CodeName() const;
};

class Client {
 public:
  explicit Client(const ClientConfig& cfg);

  // GET /config, then the version probe (wildbridge.md §10): POST
  // /get/isManualOverrideActive ("Not Found" before may2026) and POST
  // /releaseSafetyControl without a token (refused by the safety build, "Not
  // Found" elsewhere; it changes nothing). Sets routes(). Throws doac::Error
  // with one line for a host that does not answer or is not WildBridge.
  AppInfo Probe();
  // Uses `build` without probing (the guardian, tests).
  void UseBuild(AppBuild build);

  // POST `route` with `body`. An empty route (the build has none) is
  // kNotFound without a request. Thread-safe.
  CommandResult Post(const std::string& route, const std::string& body = "") const;
  CommandResult Stick(const Sticks& s) const { return Post(routes_.stick, s.Body()); }
  // POST /get/isManualOverrideActive: 1 true, 0 false, -1 unknown.
  int ManualOverride() const;

  const RouteTable& routes() const { return routes_; }
  const ClientConfig& config() const { return cfg_; }

 private:
  ClientConfig cfg_;
  RouteTable routes_;
};

struct TelemetryLinkConfig {
  std::string host;
  int port = kTelemetryPort;
  size_t max_line_bytes = 1 << 20;  // a longer line is refused (and its bytes dropped)
  double connect_timeout_s = 1.0;
  double reconnect_s = 0.2;  // wait before reconnecting after a loss
};

struct TelemetryStats {
  uint64_t lines = 0;       // every complete line
  uint64_t distinct = 0;    // valid, non-empty lines that differ from the previous one
  uint64_t duplicates = 0;  // valid lines identical to the previous one
  uint64_t empty = 0;       // `{}`: no aircraft
  uint64_t bad = 0;         // not a JSON object
  uint64_t too_long = 0;    // over max_line_bytes
  uint64_t connects = 0;
};

// The newest record and when it came, on the link's clock.
struct TelemetrySample {
  bool valid = false;     // a valid, non-empty record arrived at least once
  TelemetryRecord rec;    // the newest one
  double line_s = -1;     // a valid, non-empty line last arrived (repeats included)
  double changed_s = -1;  // the record last changed
  bool connected = false;
};

// Keeps a connection to the telemetry port on its own thread, reconnecting
// after a loss, and holds the newest valid record. Lines that fail to parse,
// `{}` lines and lines over the cap are counted and never replace it; the
// first of each kind is kept in last_error().
class TelemetryLink {
 public:
  // `clock` (seconds) stamps the samples; default: Monotonic(). `on_line`,
  // when set, runs on the link's thread after each line is handled.
  TelemetryLink(const TelemetryLinkConfig& cfg, std::function<double()> clock = {},
                std::function<void()> on_line = {});
  ~TelemetryLink();
  TelemetryLink(const TelemetryLink&) = delete;
  TelemetryLink& operator=(const TelemetryLink&) = delete;

  TelemetrySample Newest() const;
  TelemetryStats stats() const;
  // "telemetry 10.0.0.5:8081: line over 1048576 bytes refused", or "".
  std::string last_error() const;

 private:
  void Loop();
  void HandleLine(std::string_view line);

  TelemetryLinkConfig cfg_;
  std::function<double()> clock_;
  std::function<void()> on_line_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  TelemetrySample sample_;
  TelemetryStats stats_;
  std::string last_line_;
  std::string error_;
  std::thread thread_;
};

}  // namespace doac::wildbridge

#endif  // DOAC_WILDBRIDGE_CLIENT_H_
