// The failsafe supervisor: one place that turns everything that can go wrong
// in flight into one action, in the manner of PX4's failsafe framework.
//
// Each control period the flight loop hands the supervisor what it knows
// (FailsafeInputs); threads that fail (video capture, perception, the record
// sink, the control step itself) hand it their error with Report(). Update()
// evaluates every condition, applies its clear rule, and returns one
// decision: the strongest action of the active conditions, by precedence
//
//   continue < hold < return < land
//
// plus whether doac may command at all (a pilot who took over latches
// "yield": doac stops commanding until Reengage()).
//
// Conditions, their actions and clear rules (docs/flight.md has the table):
//   stale_perception  hold    no processed frame for perception_timeout_s;
//                             clears on the next processed frame.
//   lost_heartbeat    hold    no vehicle heartbeat for heartbeat_timeout_s;
//                             clears once heartbeats stayed fresh for
//                             link_regain_s.
//   video_error       hold    a capture-thread error (Report); clears when a
//                             frame arrives after the error.
//   video_stall       hold    no video frame for video_stall_s; clears on the
//                             next frame.
//   battery_low       return  battery below battery_low_frac (action
//                             configurable: hold, return or land); latched.
//   battery_critical  land    battery below battery_critical_frac; latched.
//   geofence          return  farther than geofence_radius_m +
//                             geofence_margin_m from home; latched.
//   operator_abort    hold    while the operator's abort flag is set; clears
//                             when the operator clears it.
//   pilot_takeover    yield   the autopilot left the control mode without
//                             doac asking; latched until Reengage().
//   lost_position     hold    no altitude or no local position (range
//                             estimate, altitude band and geofence are off);
//                             clears when both are back.
//   sink_error        hold    the log/capture sink failed (disk full);
//                             latched: the flight cannot be recorded.
//   control_error     hold    the control step threw; latched.
//   return_refused    land    the autopilot refused RTL
//                             (OnCommandResult); latched.
//
// Every raise, clear and action change goes to the log callback with its
// cause, from the thread that calls Update().
#ifndef DOAC_VEHICLE_FAILSAFE_H_
#define DOAC_VEHICLE_FAILSAFE_H_

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "core/types.h"
#include "vehicle/safety.h"
#include "vehicle/vehicle.h"

namespace doac {

// Ordered by precedence: a larger value wins.
enum class FailsafeAction { kContinue = 0, kHold = 1, kReturn = 2, kLand = 3 };
// "continue", "hold", "return", "land".
const char* FailsafeActionName(FailsafeAction a);

enum class FailsafeCondition {
  kStalePerception,
  kLostHeartbeat,
  kVideoError,
  kVideoStall,
  kBatteryLow,
  kBatteryCritical,
  kGeofence,
  kOperatorAbort,
  kPilotTakeover,
  kLostPosition,
  kSinkError,
  kControlError,
  kReturnRefused,
  kCount,  // not a condition
};
// "stale_perception", "lost_heartbeat", ...
const char* FailsafeConditionName(FailsafeCondition c);

struct FailsafeConfig {
  double perception_timeout_s = 0.5;
  double heartbeat_timeout_s = 1.5;
  double link_regain_s = 1.0;
  double video_stall_s = 1.0;
  double battery_low_frac = 0.2;
  FailsafeAction battery_low_action = FailsafeAction::kReturn;
  double battery_critical_frac = 0.1;
  double geofence_radius_m = 300;
  double geofence_margin_m = 10;
};
// The supervisor's settings from section "safety" (its watchdog timeouts,
// battery thresholds and action, geofence radius); the rest keep defaults.
FailsafeConfig FailsafeFromSafety(const SafetyConfig& s);

// What the flight loop knows at one control period. Times are on one clock.
struct FailsafeInputs {
  double now_s = 0;
  double last_perception_s = -1e9;  // newest processed frame
  double last_frame_s = -1e9;       // newest video frame that arrived
  double last_heartbeat_s = -1e9;   // newest vehicle heartbeat
  Telemetry telemetry;              // battery, position, altitude
  bool operator_abort = false;
  // The vehicle reports its control mode (OFFBOARD / GUIDED) active. Once
  // it was seen, losing it without a doac return/land is pilot takeover.
  bool in_control = false;
  std::string mode;  // the autopilot's mode name, for the log
  // Conditions this phase does not watch: take-off has no perception yet,
  // and a flight without video has no video stall.
  bool watch_perception = true;
  bool watch_video = true;
};

struct FailsafeDecision {
  FailsafeAction action = FailsafeAction::kContinue;
  // The condition that set `action` (meaningless while kContinue).
  FailsafeCondition cause = FailsafeCondition::kCount;
  // False while a pilot takeover is latched: send nothing, not even hover.
  bool may_command = true;
  std::vector<FailsafeCondition> active;  // every active condition
  std::string message;                    // the cause's detail

  bool Active(FailsafeCondition c) const;
  // "continue", "hold: stale_perception (no processed frame for 0.62 s)",
  // "yield: pilot_takeover (...)".
  std::string Describe() const;
};

// One entry of the failsafe log.
struct FailsafeEvent {
  enum Kind { kRaised, kCleared, kAction };
  double t = 0;
  Kind kind = kAction;
  FailsafeCondition condition = FailsafeCondition::kCount;  // raised/cleared, or the cause
  FailsafeAction action = FailsafeAction::kContinue;        // the action after the event
  FailsafeAction previous = FailsafeAction::kContinue;
  bool may_command = true;
  std::string message;
  // "12.345 action hold<-continue cause=stale_perception no processed frame for 0.62 s"
  std::string ToLine() const;
};
using FailsafeLog = std::function<void(const FailsafeEvent&)>;

class FailsafeSupervisor {
 public:
  explicit FailsafeSupervisor(const FailsafeConfig& cfg, FailsafeLog log = {});

  // Evaluates every condition at `in.now_s` and returns the decision.
  // Call from the control loop (one thread).
  FailsafeDecision Update(const FailsafeInputs& in);
  // The decision of the last Update.
  FailsafeDecision last() const;

  // Raises an event condition (video_error, sink_error, control_error) with
  // its message, from any thread. It takes effect at the next Update, which
  // logs it. Other conditions are computed from the inputs and ignored here.
  void Report(FailsafeCondition c, const std::string& message);
  // The result of a return/land command the loop sent for a decision: a
  // refused return escalates to land (return_refused).
  void OnCommandResult(FailsafeAction action, const VehicleResult& r);
  // Clears a latched pilot takeover (the operator's explicit re-engage). The
  // loop then takes control again (StartOffboard, Engage).
  void Reengage();

  const FailsafeConfig& config() const { return cfg_; }

 private:
  struct State {
    bool active = false;
    double since_s = 0;
    std::string message;
  };
  struct Pending {
    FailsafeCondition c;
    std::string message;
  };
  void Set(FailsafeCondition c, bool on, double now, const std::string& message,
           std::vector<FailsafeEvent>* events);
  FailsafeAction ActionOf(FailsafeCondition c) const;

  FailsafeConfig cfg_;
  FailsafeLog log_;
  mutable std::mutex mu_;  // guards pending_, reengage_, last_
  std::vector<Pending> pending_;
  bool reengage_ = false;
  FailsafeDecision last_;
  // Control-loop state (Update's thread only).
  State state_[static_cast<int>(FailsafeCondition::kCount)];
  double video_error_frame_s_ = 0;  // last_frame_s when video_error was raised
  double heartbeat_fresh_since_ = -1;
  bool seen_in_control_ = false;
};

}  // namespace doac

#endif  // DOAC_VEHICLE_FAILSAFE_H_
