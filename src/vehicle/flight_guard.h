// The failsafe supervisor's hand on the vehicle: the one place a flight loop
// (take-off, the mission) asks the FailsafeSupervisor what to do and has it
// carried out.
//
// Each control period:
//
//   FlightGuard guard(vehicle, &supervisor);
//   FailsafeDecision d = guard.Check(loop);   // loop: clock, perception, video, abort
//   if (guard.Enforce(d)) vehicle->SendVelocity(limiter.Filter(cmd, ...).cmd);
//
// Enforce carries out a decision that is not "continue":
//   hold    zero velocity (the stream keeps flowing);
//   return  ReturnToLaunch once; a refusal goes back to the supervisor,
//           which escalates to land; hover meanwhile;
//   land    Land once; a refused land is retried every second, hover
//           meanwhile;
//   yield   (pilot takeover) StopOffboard once: nothing is sent at all
//           until the supervisor is re-engaged, then StartOffboard + Engage.
// It returns true only for "continue": then, and only then, the loop sends
// its own (limited) command.
#ifndef DOAC_VEHICLE_FLIGHT_GUARD_H_
#define DOAC_VEHICLE_FLIGHT_GUARD_H_

#include <string>

#include "vehicle/failsafe.h"
#include "vehicle/vehicle.h"

namespace doac {

// What the loop knows that the vehicle does not, at one control period, on
// the loop's clock.
struct LoopState {
  double now_s = 0;
  double last_perception_s = -1e9;
  double last_frame_s = -1e9;
  bool abort = false;
  bool watch_perception = true;  // false before the mission (take-off)
  bool watch_video = true;
};

class FlightGuard {
 public:
  // Neither pointer is owned; both must outlive the guard.
  FlightGuard(Vehicle* vehicle, FailsafeSupervisor* supervisor);

  // The supervisor's inputs: `loop` plus the vehicle's telemetry, status and
  // heartbeat age (moved from the vehicle's clock onto the loop's).
  FailsafeInputs Inputs(const LoopState& loop) const;
  // Inputs + FailsafeSupervisor::Update. `used`, when given, receives the
  // inputs (the loop's SafetyInputs take the same telemetry and heartbeat).
  FailsafeDecision Check(const LoopState& loop, FailsafeInputs* used = nullptr);
  // Carries out `d` (see above). True when the loop may send its command.
  bool Enforce(const FailsafeDecision& d, double now_s);
  // The control loop threw: the supervisor holds (control_error, logged
  // with its cause) and the hover goes out. `loop` is the state now.
  void OnControlError(const std::string& what, const LoopState& loop);

  // The result of the newest return / land command (ok before any).
  const VehicleResult& last_command() const { return last_command_; }
  // True once a return or land was accepted: the autopilot flies now, and
  // the mission is over.
  bool handed_off() const { return handed_off_; }
  bool yielded() const { return yielded_; }

 private:
  Vehicle* vehicle_;
  FailsafeSupervisor* supervisor_;
  FailsafeAction commanded_ = FailsafeAction::kContinue;  // return/land sent for
  double last_try_s_ = -1e9;
  VehicleResult last_command_;
  bool handed_off_ = false;
  bool yielded_ = false;
};

}  // namespace doac

#endif  // DOAC_VEHICLE_FLIGHT_GUARD_H_
