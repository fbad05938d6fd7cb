// The simulator as a MAVLink autopilot: a sim::World behind a UDP socket
// that behaves like PX4 (OFFBOARD) or ArduCopter (GUIDED) as far as doac,
// QGroundControl or a script can tell: heartbeat at 1 Hz, telemetry at
// 10-50 Hz, COMMAND_LONG with COMMAND_ACK (mode, arm, takeoff, land, RTL,
// camera), and velocity + yaw-rate setpoints in LOCAL_NED / BODY_NED /
// BODY_OFFSET_NED. Like PX4 it refuses OFFBOARD without a setpoint stream,
// and it hovers when setpoints stop for `setpoint_timeout_s`.
//
// Time is the world's: Step(dt) advances it, so a test can run it in lockstep
// faster than real time, and Run() paces it against the wall clock.
#ifndef DOAC_SIMLINK_SIM_AUTOPILOT_H_
#define DOAC_SIMLINK_SIM_AUTOPILOT_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mavlink/udp.h"
#include "sim/world.h"

namespace doac {

struct SimAutopilotConfig {
  std::string flavour = "px4";  // "px4" or "ardupilot"
  double telemetry_hz = 20;     // 10..50
  double setpoint_timeout_s = 0.5;
  bool start_on_ground = false;  // false: airborne, armed, holding (handed over)
  double climb_mps = 1.5;        // takeoff
  double descent_mps = 0.8;      // land
  double rtl_speed_mps = 5.0;
  int sysid = 1;
  int compid = 1;
  // Its own ceiling above home (m): NAV_TAKEOFF above it is DENIED and no
  // mode climbs past it, as a real autopilot's altitude limit.
  double ceiling_m = 150;
};

class SimAutopilot {
 public:
  // `url`: "udp://:PORT" listens (port 0 picks a free one) and answers the
  // first ground station that speaks; "udp://HOST:PORT" sends to a ground
  // station listening there, as PX4 SITL does to QGroundControl on 14550.
  // Flies `world`, which must outlive this object.
  SimAutopilot(sim::World* world, const std::string& url, const SimAutopilotConfig& cfg);

  // Handles every queued message, waiting up to `timeout_ms` for the first.
  void Service(int timeout_ms);
  // Advances the world by dt under the current mode and sends whatever
  // telemetry falls due on sim time.
  void Step(double dt);
  // Services and steps against the wall clock at `rate_hz` until `stop`.
  void Run(const std::atomic<bool>& stop, double rate_hz = 50);

  // Test hook: a dead radio. While false nothing at all is sent.
  void set_transmitting(bool on) { transmitting_ = on; }
  // Fault hooks for the software-in-the-loop fault matrix, safe from any
  // thread. While false no position is sent (GLOBAL_POSITION_INT,
  // LOCAL_POSITION_NED), as with a lost GPS / EKF.
  void set_position_valid(bool on) { position_valid_ = on; }
  // The pilot flips the RC mode switch: at the next Step the autopilot
  // leaves OFFBOARD / GUIDED for position hold (PX4 POSCTL, ArduCopter
  // LOITER), as the heartbeat then reports.
  void SimulatePilotTakeover() { pilot_takeover_ = true; }
  // Runs `f` on the world at the next Step, on the autopilot's thread (e.g.
  // drain the battery, blow the drone off course).
  void InjectFault(std::function<void(sim::World*)> f);

  int port() const { return link_.local_port(); }
  // Sim time, readable from any thread (a clock for MavlinkVehicle).
  double now() const { return now_; }
  bool armed() const { return armed_; }
  std::string mode() const;
  bool in_control_mode() const { return mode_ == Mode::kControl; }
  uint64_t setpoints_received() const { return setpoints_; }
  uint64_t messages_sent() const { return link_.sent(); }
  int camera_triggers() const { return triggers_; }
  // The newest setpoint as a body-frame command, and its sim time.
  const Command& last_setpoint() const { return setpoint_; }
  double last_setpoint_t() const { return setpoint_t_; }
  // What Step flew during the last call (after mode logic and timeouts).
  const Command& applied() const { return applied_; }
  const sim::World& world() const { return *world_; }

 private:
  enum class Mode { kHold, kControl, kTakeoff, kLand, kRtl };
  void Handle(const mavlink::Received& r);
  void HandleCommand(const mavlink::CommandLong& c);
  void Ack(uint16_t command, uint8_t result);
  void SendTelemetry();
  uint32_t CustomMode() const;
  bool px4() const { return cfg_.flavour != "ardupilot"; }

  sim::World* world_;
  SimAutopilotConfig cfg_;
  mavlink::UdpLink link_;
  std::atomic<bool> transmitting_{true};
  std::atomic<bool> position_valid_{true};
  std::atomic<bool> pilot_takeover_{false};
  std::mutex fault_mu_;
  std::vector<std::function<void(sim::World*)>> faults_;
  std::atomic<bool> armed_{true};
  Mode mode_ = Mode::kHold;
  double takeoff_alt_ = 0;
  Command setpoint_;
  double setpoint_t_ = -1e9;
  Command applied_;
  std::atomic<uint64_t> setpoints_{0};
  std::atomic<int> triggers_{0};
  double next_tel_ = 0, next_hb_ = 0, next_sys_ = 0;
  std::atomic<double> now_{0};
};

// Parses "--autopilot" style flavour names; throws doac::Error.
std::string CheckFlavour(const std::string& flavour);

}  // namespace doac

#endif  // DOAC_SIMLINK_SIM_AUTOPILOT_H_
