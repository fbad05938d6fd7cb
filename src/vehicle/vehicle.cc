#include "vehicle/vehicle.h"

#include "core/clock.h"
#include "vehicle/failsafe.h"
#include "vehicle/safety.h"
#include "vehicle/takeoff.h"

namespace doac {

const char* VehicleResult::CodeName() const {
  switch (code) {
    case kOk:
      return "ok";
    case kDenied:
      return "denied";
    case kTemporarilyRejected:
      return "temporarily_rejected";
    case kInProgress:
      return "in_progress";
    case kTimeout:
      return "timeout";
    case kNoLink:
      return "no_link";
  }
  return "?";
}

std::string VehicleResult::ToString() const {
  if (ok()) return "ok";
  return std::string(CodeName()) + (message.empty() ? "" : ": " + message);
}

VehicleResult Vehicle::Takeoff(double alt_m) {
  const SafetyLimiter limiter{SafetyConfig{}};
  FailsafeSupervisor supervisor(FailsafeFromSafety(limiter.config()));
  TakeoffOptions o;
  o.alt_m = alt_m;
  const TakeoffResult r = RunTakeoff(this, limiter, &supervisor, RealClock::Default(), o);
  if (r.ok()) return VehicleResult::Ok();
  if (!r.vehicle.ok()) return r.vehicle;
  return VehicleResult::Fail(VehicleResult::kDenied, r.message);
}

}  // namespace doac
