// A vehicle doac can fly: telemetry in, body-frame velocity + yaw-rate
// setpoints and camera triggers out. Backends: the in-process simulator and
// MAVLink over UDP (PX4 offboard / ArduPilot guided).
//
// The contract every backend keeps:
// - Commands that the autopilot can refuse (Engage, BeginClimb, HoldPosition,
//   Land, ReturnToLaunch, StartOffboard, StopOffboard) return a VehicleResult that
//   says what happened; none of them is fire-and-forget.
// - Setpoint streaming is explicit. StartOffboard() starts it; StopOffboard(),
//   HoldPosition(), Land() and ReturnToLaunch() stop it, and after that neither Hover() nor
//   SendVelocity() restarts it: only another StartOffboard() does. (Before the
//   first StartOffboard, the first SendVelocity starts the stream, so a pilot
//   can hand over by switching the autopilot to OFFBOARD/GUIDED.)
// - Take-off is not a vehicle call: RunTakeoff (vehicle/takeoff.h) climbs
//   through the safety layer and the failsafe supervisor.
#ifndef DOAC_VEHICLE_VEHICLE_H_
#define DOAC_VEHICLE_VEHICLE_H_

#include <memory>
#include <string>

#include "core/config.h"
#include "core/types.h"

namespace doac {

// Seconds on the process's monotonic clock (RealClock::Default()).
double MonotonicSeconds();

// The outcome of a command to the vehicle.
struct VehicleResult {
  enum Code {
    kOk,                   // done (MAVLink: ACCEPTED)
    kDenied,               // refused for good (DENIED, UNSUPPORTED, FAILED, CANCELLED)
    kTemporarilyRejected,  // refused now, may work later (TEMPORARILY_REJECTED)
    kInProgress,           // still running when doac stopped waiting (IN_PROGRESS)
    kTimeout,              // the link is up but no answer came
    kNoLink,               // no vehicle heartbeat
  };
  Code code = kOk;
  std::string message;  // one line for the operator; empty when ok

  bool ok() const { return code == kOk; }
  // Usable in `if (!vehicle->Land())`.
  operator bool() const { return ok(); }  // NOLINT(google-explicit-constructor)
  // "ok", "denied", "temporarily_rejected", "in_progress", "timeout", "no_link".
  const char* CodeName() const;
  // "denied: NAV_LAND refused (DENIED)", or "ok".
  std::string ToString() const;

  static VehicleResult Ok() { return {}; }
  static VehicleResult Fail(Code code, std::string message) { return {code, std::move(message)}; }
};

struct VehicleStatus {
  bool connected = false;  // a heartbeat within the timeout
  bool armed = false;
  bool in_control = false;       // offboard / guided mode active
  bool streaming = false;        // doac is streaming setpoints (StartOffboard)
  double last_heartbeat_s = -1;  // vehicle clock of the newest heartbeat
  std::string mode;
};

class Vehicle {
 public:
  virtual ~Vehicle() = default;
  // Newest telemetry (non-blocking).
  virtual Telemetry GetTelemetry() = 0;
  virtual VehicleStatus GetStatus() = 0;
  // Sets the body-frame velocity + yaw-rate setpoint that the stream
  // carries. Callers go through SafetyLimiter (vehicle/safety.h) first;
  // backends do not re-check. After StopOffboard it is ignored.
  virtual void SendVelocity(const Command& cmd) = 0;
  // Zero velocity, hold position. Never restarts a stopped stream.
  void Hover() { SendVelocity(Command{}); }
  // Takes a photo with the vehicle's camera where it has one.
  virtual void TriggerCamera() {}

  // Starts streaming setpoints (zero velocity until SendVelocity), without
  // changing the autopilot's mode.
  virtual VehicleResult StartOffboard() = 0;
  // Stops streaming; the autopilot falls back to its own hold/failsafe.
  virtual VehicleResult StopOffboard() = 0;
  // Takes control: StartOffboard, waits for the link, switches to the
  // control mode (PX4 OFFBOARD, ArduPilot GUIDED) and arms. Bounded by the
  // backend's command timeouts.
  virtual VehicleResult Engage() = 0;
  // After Engage, for autopilots that will not leave the ground on velocity
  // setpoints (ArduCopter GUIDED): starts the autopilot's own take-off to
  // `alt_m`. Others return ok and climb on the setpoints RunTakeoff sends.
  virtual VehicleResult BeginClimb(double alt_m) {
    (void)alt_m;
    return VehicleResult::Ok();
  }
  // True when BeginClimb hands the climb to the autopilot, which then
  // ignores setpoints until it is done (stop it with HoldPosition).
  virtual bool AutopilotClimbs() { return false; }
  // Stops whatever the vehicle does and holds position in the autopilot's
  // own hold mode (PX4 AUTO.LOITER, ArduCopter LOITER); streaming stops. The
  // way to stop an autopilot-driven climb (BeginClimb), which ignores
  // setpoints.
  virtual VehicleResult HoldPosition() = 0;
  virtual VehicleResult Land() = 0;
  virtual VehicleResult ReturnToLaunch() = 0;
  // The clock of VehicleStatus::last_heartbeat_s (seconds), so watchdogs can
  // compare against it: monotonic time for real links, sim time in process.
  virtual double Now() { return MonotonicSeconds(); }

  // Compatibility for callers not yet on RunTakeoff: the supervised take-off
  // with SafetyConfig's default limits, the real clock and no stop flags.
  // New code calls RunTakeoff with the flight's own limiter and supervisor.
  VehicleResult Takeoff(double alt_m);
};

// Opens a vehicle by URL: "sim" (in process), "mavlink:udp://HOST:PORT"
// (send to an autopilot), "mavlink:udp://:PORT" (listen). Throws doac::Error
// for a malformed URL.
std::unique_ptr<Vehicle> OpenVehicle(const std::string& url, const Json& config);

}  // namespace doac

#endif  // DOAC_VEHICLE_VEHICLE_H_
