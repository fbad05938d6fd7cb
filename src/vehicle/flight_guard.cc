#include "vehicle/flight_guard.h"

namespace doac {
namespace {
constexpr double kRetryS = 1.0;  // a refused land is sent again this often
}  // namespace

FlightGuard::FlightGuard(Vehicle* vehicle, FailsafeSupervisor* supervisor)
    : vehicle_(vehicle), supervisor_(supervisor) {}

FailsafeInputs FlightGuard::Inputs(const LoopState& loop) const {
  const VehicleStatus vs = vehicle_->GetStatus();
  FailsafeInputs in;
  in.now_s = loop.now_s;
  in.last_perception_s = loop.last_perception_s;
  in.last_frame_s = loop.last_frame_s;
  in.operator_abort = loop.abort;
  in.watch_perception = loop.watch_perception;
  in.watch_video = loop.watch_video;
  // The heartbeat's age on the vehicle's clock, moved onto the loop's.
  in.last_heartbeat_s =
      vs.last_heartbeat_s < 0 ? -1e9 : loop.now_s - (vehicle_->Now() - vs.last_heartbeat_s);
  in.telemetry = vehicle_->GetTelemetry();
  in.in_control = vs.in_control;
  in.mode = vs.mode;
  return in;
}

FailsafeDecision FlightGuard::Check(const LoopState& loop, FailsafeInputs* used) {
  const FailsafeInputs in = Inputs(loop);
  if (used) *used = in;
  return supervisor_->Update(in);
}

bool FlightGuard::Enforce(const FailsafeDecision& d, double now_s) {
  if (!d.may_command) {
    if (!yielded_) vehicle_->StopOffboard();  // the pilot flies: send nothing
    yielded_ = true;
    return false;
  }
  if (yielded_) {  // re-engaged by the operator
    yielded_ = false;
    vehicle_->StartOffboard();
    last_command_ = vehicle_->Engage();
    if (!last_command_) {
      supervisor_->Report(FailsafeCondition::kControlError,
                          "re-engage refused: " + last_command_.ToString());
    }
  }
  switch (d.action) {
    case FailsafeAction::kContinue:
      return !handed_off_;
    case FailsafeAction::kHold:
      vehicle_->Hover();
      return false;
    case FailsafeAction::kReturn:
    case FailsafeAction::kLand: {
      const bool stronger = d.action > commanded_;
      const bool retry = !last_command_.ok() && now_s - last_try_s_ >= kRetryS;
      if (stronger || (d.action == commanded_ && !handed_off_ && retry)) {
        commanded_ = d.action;
        last_try_s_ = now_s;
        last_command_ =
            d.action == FailsafeAction::kLand ? vehicle_->Land() : vehicle_->ReturnToLaunch();
        supervisor_->OnCommandResult(d.action, last_command_);
        if (last_command_) handed_off_ = true;
      }
      if (!handed_off_) vehicle_->Hover();
      return false;
    }
  }
  return false;
}

void FlightGuard::OnControlError(const std::string& what, const LoopState& loop) {
  supervisor_->Report(FailsafeCondition::kControlError, what);
  try {
    Enforce(Check(loop), loop.now_s);  // control_error holds: the hover goes out
  } catch (...) {
    vehicle_->Hover();  // whatever failed, never leave the last command flying
  }
}

}  // namespace doac
