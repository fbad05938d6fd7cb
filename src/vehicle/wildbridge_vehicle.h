// A DJI drone through the WildBridge app on its remote controller
// (../shared/wildbridge.md), behind the same Vehicle contract as MAVLink and
// the Anafi. doac speaks the app's protocol itself (src/wildbridge/).
//
// Conventions followed:
// - Connection: GET /config and the version probe pick the route table
//   (wildbridge::Client::Probe); telemetry is the app's TCP stream
//   (wildbridge::TelemetryLink), with a cap on the length of one line.
// - Replies prove nothing: every command answers "200 OK" once parsed. A
//   reply text of REJECTED, Not Found, Invalid or Error is a refusal; a
//   dispatched command is done only when telemetry shows it (take-off,
//   land, return home, virtual stick on), within its timeout.
// - The heartbeat is the newest telemetry line that differs from the one
//   before: the app repeats its cached line at ~100/s even when the
//   aircraft stopped updating it, so a repeat is not a sign of life. A
//   record without a position (`{}`, null fields, 0,0) leaves the position
//   unknown (lost_position), never zero.
// - Setpoints: virtual sticks at `stick_hz`, mapped from body-frame velocity
//   and yaw rate through the stick scale. The app has no stick watchdog,
//   so doac sends an explicit zero whenever the setpoint is older than
//   `setpoint_timeout_s`, the link is stale, after StopOffboard(),
//   HoldPosition(), Land() and ReturnToLaunch(), on every error and when
//   this object is destroyed. (`doac fly` adds the guardian process,
//   wildbridge/guardian.h, for when doac itself dies.)
// - Pilot takeover: the app's manual-override latch (telemetry
//   isManualOverrideActive, or a stick answered REJECTED), or the aircraft
//   leaving VIRTUAL_STICK without doac asking, ends in_control.
#ifndef DOAC_VEHICLE_WILDBRIDGE_VEHICLE_H_
#define DOAC_VEHICLE_WILDBRIDGE_VEHICLE_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "vehicle/vehicle.h"
#include "wildbridge/client.h"
#include "wildbridge/guardian.h"
#include "wildbridge/net.h"

namespace doac {

// Section "vehicle.wildbridge" of the configuration.
struct WildbridgeVehicleConfig {
  int telemetry_port = 0;           // 0: the port GET /config names
  double stick_hz = 20;             // 5..50
  wildbridge::StickScale stick;     // stick_horizontal_mps, stick_vertical_mps, ...
  double setpoint_timeout_s = 0.5;  // older setpoints become a zero stick
  double link_timeout_s = 1.5;      // safety.heartbeat_timeout_s
  double http_timeout_s = 1.0;      // one command, connect to reply
  double connect_timeout_s = 5;     // probe and first telemetry
  double takeoff_timeout_s = 30;    // /send/takeoff until airborne above takeoff_done_alt_m
  double command_timeout_s = 5;     // land / RTH / virtual stick until telemetry shows it
  double takeoff_done_alt_m = 1.0;  // the app's auto take-off hovers about 1.2 m up
  size_t max_line_bytes = 1 << 20;  // a longer telemetry line is refused
  std::string safety_token;         // X-Safety-Token to send ("": none)
  wildbridge::SafeAction guardian_action = wildbridge::SafeAction::kHover;
  int discovery_port = 30000;  // wildbridge:auto
  std::string discovery_target = "255.255.255.255";
  double discovery_timeout_s = 3;
  double gimbal_pitch_deg = -90;  // reported until telemetry has the gimbal
};
WildbridgeVehicleConfig WildbridgeVehicleFromConfig(const Json& config);  // throws doac::Error

class WildbridgeVehicle : public Vehicle {
 public:
  // Probes host:http_port (throws doac::Error, one line, for a host that
  // does not answer or is not WildBridge) and starts the telemetry link and
  // the stick stream. `clock` (seconds) times freshness and setpoints.
  WildbridgeVehicle(const std::string& host, int http_port, const WildbridgeVehicleConfig& cfg,
                    std::function<double()> clock = {});
  ~WildbridgeVehicle() override;

  Telemetry GetTelemetry() override;
  VehicleStatus GetStatus() override;
  void SendVelocity(const Command& cmd) override;
  VehicleResult StartOffboard() override;
  VehicleResult StopOffboard() override;
  // Waits for telemetry with a position; refuses while the manual-override
  // latch is set. Airborne: enables virtual sticks and waits for
  // VIRTUAL_STICK. On the ground: BeginClimb does it after the take-off.
  VehicleResult Engage() override;
  // On the ground: /send/takeoff until airborne above takeoff_done_alt_m,
  // then virtual sticks on; RunTakeoff climbs the rest with sticks.
  VehicleResult BeginClimb(double alt_m) override;
  VehicleResult HoldPosition() override;  // zero stick: the aircraft hovers in VIRTUAL_STICK
  VehicleResult Land() override;
  VehicleResult ReturnToLaunch() override;
  double Now() override { return clock_(); }

  const wildbridge::AppInfo& app() const { return info_; }
  const wildbridge::Client& client() const { return *client_; }
  wildbridge::TelemetryStats telemetry_stats() const { return tel_->stats(); }
  // The first telemetry error ("line over ... refused", "not JSON"), or "".
  std::string telemetry_error() const { return tel_->last_error(); }
  uint64_t sticks_sent() const { return sticks_sent_; }
  // Counts setpoints (SendVelocity, StartOffboard, StopOffboard): the newest
  // one whose stick the app has answered (a lockstep simulation waits on it).
  uint64_t setpoints_delivered() const { return delivered_; }
  uint64_t sticks_failed() const { return sticks_failed_; }
  uint64_t sticks_saturated() const { return sticks_saturated_; }
  // The newest stick sent and the reply to it.
  wildbridge::Sticks last_stick() const;
  std::string last_stick_reply() const;

 private:
  void TxLoop();
  // The stick to stream now; caller holds mu_.
  wildbridge::Sticks StickNow(double now);
  // Sends `s`; true when the app answered.
  bool SendStick(const wildbridge::Sticks& s);
  VehicleResult Dispatch(const std::string& what, const std::string& route);
  bool WaitTelemetry(const std::function<bool(const wildbridge::TelemetryRecord&)>& pred,
                     double timeout_s);
  bool Fresh(const wildbridge::TelemetrySample& s) const;
  bool Landed(const wildbridge::TelemetryRecord& r) const;

  WildbridgeVehicleConfig cfg_;
  std::function<double()> clock_;
  std::unique_ptr<wildbridge::Client> client_;
  wildbridge::AppInfo info_;
  std::unique_ptr<wildbridge::TelemetryLink> tel_;
  std::atomic<bool> stop_{false};
  std::thread tx_;
  std::mutex tx_mu_;  // one stick request at a time, in order

  mutable std::mutex mu_;
  std::condition_variable cv_;
  double t0_ = 0;
  ::doac::Command cmd_;
  double cmd_time_ = -1e9;
  bool streaming_ = true;
  bool stopped_ = false;
  bool engaged_ = false;         // doac asked for virtual sticks and has them
  bool rejected_ = false;        // a stick came back REJECTED (manual override, authority)
  double last_answer_s_ = -1e9;  // clock_() of the newest HTTP reply
  uint64_t setpoints_ = 0;       // bumped by every new setpoint (wakes the stream)
  wildbridge::Sticks last_stick_;
  std::string last_reply_;
  std::atomic<uint64_t> sticks_sent_{0}, sticks_failed_{0}, sticks_saturated_{0};
  std::atomic<uint64_t> delivered_{0};
  std::atomic<bool> error_said_{false};
};

// "wildbridge:HOST[:PORT]" (PORT: the app's HTTP port, 8080 by default) or
// "wildbridge:auto" (UDP discovery), with section vehicle.wildbridge of
// `config`. Throws doac::Error for a malformed URL or an app that does not
// answer.
std::unique_ptr<Vehicle> OpenWildbridgeVehicle(const std::string& url, const Json& config);
// The host and HTTP port a wildbridge: URL names (discovery run for
// "auto"); throws doac::Error like OpenWildbridgeVehicle.
wildbridge::Address ResolveWildbridgeUrl(const std::string& url,
                                         const WildbridgeVehicleConfig& cfg);

}  // namespace doac

#endif  // DOAC_VEHICLE_WILDBRIDGE_VEHICLE_H_
