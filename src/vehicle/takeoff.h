// Take-off as a supervised flight phase.
//
// RunTakeoff takes control of the vehicle (Engage), then climbs to the
// wanted altitude one control period at a time: every climb setpoint goes
// through the SafetyLimiter (vertical speed, ceiling) and every period asks
// the FailsafeSupervisor first. It ends, always within a bounded time, when
//   - the altitude is reached (hover, kReached);
//   - the stop flag is set (a signal): hover, kStopped;
//   - the pilot takes over: streaming stops, kPilotTakeover;
//   - the supervisor asks for return or land: carried out, kFailsafe;
//   - the time runs out: hover, kTimeout;
//   - the vehicle refuses (Engage, BeginClimb): kRefused.
// An operator abort or a supervisor hold (lost link, lost position) holds
// the climb while it lasts, within the same time bound. A climb that the
// autopilot flies itself (ArduCopter NAV_TAKEOFF) is stopped with
// HoldPosition.
#ifndef DOAC_VEHICLE_TAKEOFF_H_
#define DOAC_VEHICLE_TAKEOFF_H_

#include <atomic>
#include <string>

#include "core/clock.h"
#include "vehicle/failsafe.h"
#include "vehicle/safety.h"
#include "vehicle/vehicle.h"

namespace doac {

struct TakeoffOptions {
  double alt_m = 0;                          // above take-off; (0, safety.max_alt_m]
  double climb_mps = 1.0;                    // the limiter caps it at safety.max_vertical_mps
  double tolerance_m = 0.5;                  // reached at alt_m - tolerance_m
  double timeout_s = 0;                      // 0: 10 s + 2 * alt_m / climb rate
  double period_s = 0.05;                    // one control period
  const std::atomic<bool>* stop = nullptr;   // a signal: end the take-off
  const std::atomic<bool>* abort = nullptr;  // operator abort: hold
};

struct TakeoffResult {
  enum End { kReached, kStopped, kPilotTakeover, kFailsafe, kTimeout, kRefused };
  End end = kReached;
  VehicleResult vehicle;  // the refusing command (kRefused) or the failsafe command
  std::string message;    // one line: why it ended
  double alt_m = 0;       // altitude at the end
  double seconds = 0;     // on the injected clock
  bool ok() const { return end == kReached; }
  // "reached", "stopped", "pilot_takeover", "failsafe", "timeout", "refused".
  const char* EndName() const;
};

// Throws doac::Error naming `what` (the flag) unless `alt_m` is finite and
// within (0, safety.max_alt_m].
void CheckTakeoffAltitude(double alt_m, const SafetyConfig& safety,
                          const std::string& what = "--takeoff");

// Runs the take-off phase described above. Throws doac::Error for a bad
// altitude (CheckTakeoffAltitude); vehicle failures come back in the result.
TakeoffResult RunTakeoff(Vehicle* vehicle, const SafetyLimiter& limiter,
                         FailsafeSupervisor* supervisor, Clock* clock, const TakeoffOptions& opts);

}  // namespace doac

#endif  // DOAC_VEHICLE_TAKEOFF_H_
