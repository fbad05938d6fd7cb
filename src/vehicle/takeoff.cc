#include "vehicle/takeoff.h"

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "vehicle/flight_guard.h"

namespace doac {
namespace {

std::string Meters(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f m", m);
  return b;
}

}  // namespace

const char* TakeoffResult::EndName() const {
  switch (end) {
    case kReached:
      return "reached";
    case kStopped:
      return "stopped";
    case kPilotTakeover:
      return "pilot_takeover";
    case kFailsafe:
      return "failsafe";
    case kTimeout:
      return "timeout";
    case kRefused:
      return "refused";
  }
  return "?";
}

void CheckTakeoffAltitude(double alt_m, const SafetyConfig& safety, const std::string& what) {
  if (!std::isfinite(alt_m) || !(alt_m > 0) || alt_m > safety.max_alt_m) {
    char b[160];
    std::snprintf(
        b, sizeof b,
        "%s %g: take-off altitude must be a number in (0, %g] m (the ceiling, safety.max_alt_m)",
        what.c_str(), alt_m, safety.max_alt_m);
    throw Error(b);
  }
}

TakeoffResult RunTakeoff(Vehicle* vehicle, const SafetyLimiter& limiter,
                         FailsafeSupervisor* supervisor, Clock* clock, const TakeoffOptions& opts) {
  CheckTakeoffAltitude(opts.alt_m, limiter.config());
  if (!(opts.climb_mps > 0) || !(opts.period_s > 0) || !(opts.tolerance_m >= 0)) {
    throw Error("take-off: climb rate and control period must be > 0");
  }
  const double t0 = clock->Now();
  const double climb = std::min(opts.climb_mps, limiter.config().max_vertical_mps);
  const double timeout = opts.timeout_s > 0 ? opts.timeout_s : 10 + 2 * opts.alt_m / climb;
  const double target = opts.alt_m - opts.tolerance_m;
  TakeoffResult res;
  auto finish = [&](TakeoffResult::End end, const std::string& why) {
    res.end = end;
    res.message = why;
    res.alt_m = vehicle->GetTelemetry().alt_rel_m;
    res.seconds = clock->Now() - t0;
    return res;
  };
  auto stopped = [&] { return opts.stop && opts.stop->load(); };

  if (stopped()) return finish(TakeoffResult::kStopped, "stopped before take-off");
  if (VehicleResult r = vehicle->Engage(); !r) {
    res.vehicle = r;
    return finish(TakeoffResult::kRefused, "take-off: " + r.ToString());
  }
  if (HasAltitude(vehicle->GetTelemetry()) && vehicle->GetTelemetry().alt_rel_m >= target) {
    vehicle->Hover();
    return finish(TakeoffResult::kReached,
                  "already at " + Meters(vehicle->GetTelemetry().alt_rel_m));
  }
  if (VehicleResult r = vehicle->BeginClimb(opts.alt_m); !r) {
    vehicle->Hover();
    res.vehicle = r;
    return finish(TakeoffResult::kRefused, "take-off: " + r.ToString());
  }
  // A climb the autopilot flies itself ignores setpoints: stop it by mode.
  const bool autopilot_climb = vehicle->AutopilotClimbs();
  auto halt = [&] {
    vehicle->Hover();
    if (autopilot_climb) res.vehicle = vehicle->HoldPosition();
  };

  FlightGuard guard(vehicle, supervisor);
  double next = clock->Now();
  while (true) {
    const double now = clock->Now();
    if (stopped()) {
      halt();
      return finish(TakeoffResult::kStopped,
                    "take-off stopped by a signal at " + Meters(vehicle->GetTelemetry().alt_rel_m));
    }
    LoopState loop;
    loop.now_s = now;
    loop.abort = opts.abort && opts.abort->load();
    loop.watch_perception = false;  // no perception or video before the mission
    loop.watch_video = false;
    FailsafeInputs fi;
    const FailsafeDecision d = guard.Check(loop, &fi);
    const Telemetry& tel = fi.telemetry;
    if (!d.may_command) {
      guard.Enforce(d, now);
      return finish(TakeoffResult::kPilotTakeover, "take-off: " + d.Describe());
    }
    if (d.action == FailsafeAction::kReturn || d.action == FailsafeAction::kLand) {
      guard.Enforce(d, now);
      res.vehicle = guard.last_command();
      return finish(
          TakeoffResult::kFailsafe,
          "take-off: " + d.Describe() + (res.vehicle ? "" : "; " + res.vehicle.ToString()));
    }
    if (HasAltitude(tel) && tel.alt_rel_m >= target) {
      vehicle->Hover();
      return finish(TakeoffResult::kReached, "reached " + Meters(tel.alt_rel_m));
    }
    if (now - t0 >= timeout) {
      halt();
      char b[128];
      std::snprintf(b, sizeof b, "take-off: did not reach %.1f m within %.0f s (at %.1f m)",
                    opts.alt_m, timeout, tel.alt_rel_m);
      return finish(TakeoffResult::kTimeout, b);
    }
    if (d.action == FailsafeAction::kHold && autopilot_climb) {
      halt();
      return finish(TakeoffResult::kFailsafe,
                    "take-off: " + d.Describe() + "; holding (" + res.vehicle.ToString() + ")");
    }
    if (d.action == FailsafeAction::kHold) {
      guard.Enforce(d, now);  // hover, and wait within the time bound for it to clear
    } else if (autopilot_climb) {
      vehicle->Hover();  // keeps the stream alive; the autopilot climbs
    } else {
      Command up;
      up.vertical = static_cast<float>(-climb);  // NED: negative climbs
      SafetyInputs in;
      in.now_s = now;
      in.telemetry = tel;
      in.last_perception_s = now;  // take-off does not depend on perception
      in.last_heartbeat_s = fi.last_heartbeat_s;
      in.abort = fi.operator_abort;
      vehicle->SendVelocity(limiter.Filter(up, in).cmd);
    }
    next += opts.period_s;
    if (next < now) next = now + opts.period_s;  // overran: no burst
    clock->SleepUntil(next);
  }
}

}  // namespace doac
