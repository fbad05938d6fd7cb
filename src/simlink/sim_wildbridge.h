// The simulator as the WildBridge app on a DJI remote controller
// (../shared/wildbridge.md), so doac's WildbridgeVehicle, the app's own
// Python client or any WildBridge ground station can fly a sim::World.
//
// What it keeps from the app, on real sockets:
// - HTTP on `http_port` (8080): a fixed pool of `http_workers` (10) threads,
//   no read timeout, requests read as the app reads them, every reply
//   "HTTP/1.1 200 OK" with LF-only header lines, the socket closed after
//   each reply. The routes, bodies and reply texts of the chosen build
//   (AppBuild), "Not Found: <uri>" for the others, "Error processing
//   request: ..." for a body that does not parse.
// - Virtual sticks latched with no watchdog: the last /send/stick flies
//   until another arrives, an abort, take-off, RTH or a manual override.
// - Telemetry on `telemetry_port` (8081): one JSON line about every 10 ms
//   to every client, the same cached line repeated until the aircraft's
//   state changes (`{}` until the aircraft "connects"), the app's keys and
//   units.
// - Discovery on UDP `discovery_port` (30000): DISCOVER_WILDBRIDGE is
//   answered with WILDBRIDGE_HERE:<ip>:<name> to the sender.
// - App-side loops at 10 Hz for gotoWPwithPID (or the safety build's
//   gotoWaypointHoldHeading) and gotoAltitude; the manual-override latch;
//   the safety build's X-Safety-Token authority.
//
// Time is the world's: Step(dt) advances it (lockstep), Run() paces it
// against the wall clock. The network is served on the emulator's own
// threads in either case.
#ifndef DOAC_SIMLINK_SIM_WILDBRIDGE_H_
#define DOAC_SIMLINK_SIM_WILDBRIDGE_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim/world.h"
#include "wildbridge/net.h"
#include "wildbridge/routes.h"
#include "wildbridge/sticks.h"
#include "wildbridge/telemetry.h"

namespace doac {

struct SimWildbridgeConfig {
  std::string bind_host;  // "" = all interfaces
  int http_port = 8080;   // 0: any free port
  int telemetry_port = 8081;
  int discovery_port = 30000;  // -1: no discovery
  wildbridge::AppBuild build = wildbridge::AppBuild::kMay2026;
  std::string drone_name = "drone_1";
  std::string advertised_ip;           // "" : bind_host if set, else the first non-loopback IPv4
  bool start_on_ground = false;        // false: airborne, hovering in GPS mode (VS off)
  bool aircraft_connected = true;      // false: `{}` lines until set_aircraft_connected(true)
  wildbridge::StickScale stick_scale;  // what a full stick flies on this aircraft
  double takeoff_alt_m = 1.2;          // DJI's auto take-off hovers this high
  double climb_mps = 1.5, descent_mps = 1.0;
  double rth_alt_m = 20, rth_speed_mps = 5;
  double telemetry_period_s = 0.01;  // the app's Thread.sleep(10); jan2026: 0.2
  int http_workers = 10;
  // Lockstep (the simulated mission): a rebuilt line goes out at once
  // instead of on the next 10 ms tick.
  bool push_on_update = false;
  std::string stick_log;  // when set: one line per /send/stick, "monotonic_s lx ly rx ry"
};

class SimWildbridge {
 public:
  // Opens the ports (throws doac::Error naming a port that is taken) and
  // flies `world`, which must outlive this object.
  SimWildbridge(sim::World* world, const SimWildbridgeConfig& cfg);
  ~SimWildbridge();

  // Advances the world by dt with what the app and the aircraft do now, and
  // rebuilds the telemetry line.
  void Step(double dt);
  // Steps against the wall clock at `rate_hz` until `stop`.
  void Run(const std::atomic<bool>& stop, double rate_hz = 50);

  int http_port() const { return http_port_; }
  int telemetry_port() const { return telemetry_port_; }
  int discovery_port() const { return discovery_port_; }
  double now() const { return now_; }  // sim time, from any thread

  // Observations (any thread).
  wildbridge::Sticks latched() const;
  uint64_t sticks_received() const { return sticks_; }
  uint64_t requests() const { return requests_; }
  // Distinct telemetry lines built so far (a lockstep plant waits on it).
  uint64_t lines_built() const { return lines_built_; }
  // Lines written to the clients, and the lines_built() of the newest one
  // written (a lockstep plant waits until doac has read it).
  uint64_t lines_sent() const { return lines_sent_; }
  uint64_t version_sent() const { return version_sent_; }
  std::string flight_mode() const;
  bool virtual_stick() const;
  bool manual_override() const;
  bool safety_authority() const;
  const sim::World& world() const { return *world_; }

  // Fault hooks (tests, `doac sim-vehicle --fault`).
  // The pilot deflects the RC sticks: the manual-override latch.
  void set_manual_override(bool on);
  // The aircraft link: while false the cached line is no longer rebuilt
  // (the app repeats its last line forever: stale telemetry).
  void set_frozen(bool on);
  // `{}` lines (no aircraft) while false.
  void set_aircraft_connected(bool on);
  // While false, no HTTP worker takes a connection: they are accepted and
  // wait unread (the app's 10 workers starved or hung).
  void set_http_answering(bool on);
  // Closes every telemetry connection and, while false, every new one.
  void set_telemetry_accepting(bool on);
  // Sent once, as is, to every telemetry client before the next line.
  void InjectTelemetryLine(const std::string& raw);

 private:
  struct Loop;  // an app-side control loop (gotoWP & co)
  void AcceptHttp();
  void Worker();
  void ServeTelemetry();
  void AcceptTelemetry();
  void ServeDiscovery();
  std::string Handle(const std::string& method, const std::string& uri, const std::string& body,
                     bool has_token, const std::string& token);
  std::string HandlePost(const std::string& uri, const std::string& body, bool safety);
  std::string ConfigJson() const;
  void RebuildLine();  // caller holds mu_
  void LogStick(const wildbridge::Sticks& s);
  bool Airborne() const;  // caller holds mu_
  std::string Mode() const;

  sim::World* world_;
  SimWildbridgeConfig cfg_;
  wildbridge::RouteTable routes_;
  wildbridge::Fd http_listen_, tel_listen_, udp_;
  int http_port_ = 0, telemetry_port_ = 0, discovery_port_ = -1;
  std::string ip_;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;

  // HTTP: accepted connections wait for a free worker.
  std::mutex q_mu_;
  std::condition_variable q_cv_;
  std::deque<int> queue_;
  std::vector<int> leaked_;  // request lines of < 3 parts: left open, as the app does

  // The app and the aircraft.
  mutable std::mutex mu_;
  enum class State { kLanded, kTakingOff, kFlying, kLanding, kGoHome };
  State state_ = State::kFlying;
  bool vs_enabled_ = false;
  bool manual_override_ = false;
  bool safety_authority_ = false;
  bool app_rth_ = false;
  wildbridge::Sticks sticks_latched_;
  std::unique_ptr<Loop> loop_;
  bool waypoint_reached_ = false, altitude_reached_ = false, yaw_reached_ = false;
  bool home_set_ = false;
  bool frozen_ = false;
  bool aircraft_ = true;
  std::atomic<bool> answering_{true};
  std::atomic<bool> tel_accepting_{true};
  std::atomic<double> now_{0};
  std::atomic<uint64_t> sticks_{0}, requests_{0}, lines_built_{0}, lines_sent_{0};
  std::atomic<uint64_t> version_sent_{0};

  // Telemetry clients and the cached line.
  std::mutex tel_mu_;
  std::condition_variable tel_cv_;
  std::string line_ = "{}";
  std::vector<std::string> injected_;
  std::vector<int> tel_clients_;
  bool tel_drop_ = false;
  std::mutex log_mu_;
  FILE* stick_log_ = nullptr;
};

}  // namespace doac

#endif  // DOAC_SIMLINK_SIM_WILDBRIDGE_H_
