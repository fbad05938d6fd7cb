#include "vehicle/safety.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace doac {
namespace {

const char* kWhere = "safety";

double Positive(const Json& s, const std::string& key, double def) {
  const double v = GetNumber(s, key, def, kWhere);
  if (!(v > 0)) throw Error("safety." + key + ": must be > 0, got " + std::to_string(v));
  return v;
}

// Removes the component of the horizontal velocity (f, l) along the unit
// vector (ux, uy) when it points that way. Returns true when it changed.
bool RemoveComponentToward(double ux, double uy, double* f, double* l) {
  const double c = *f * ux + *l * uy;
  if (c <= 1e-12) return false;
  *f -= c * ux;
  *l -= c * uy;
  return true;
}

}  // namespace

SafetyConfig SafetyFromConfig(const Json& config) {
  const Json& s = GetSection(config, "safety", "");
  SafetyConfig c;
  c.max_speed_mps = Positive(s, "max_speed_mps", c.max_speed_mps);
  c.max_vertical_mps = Positive(s, "max_vertical_mps", c.max_vertical_mps);
  c.max_yaw_rate_rps = Positive(s, "max_yaw_rate_rps", c.max_yaw_rate_rps);
  c.min_alt_m = GetNumber(s, "min_alt_m", c.min_alt_m, kWhere);
  c.max_alt_m = GetNumber(s, "max_alt_m", c.max_alt_m, kWhere);
  if (!(c.max_alt_m > c.min_alt_m)) {
    throw Error("safety.max_alt_m: must be above safety.min_alt_m (" + std::to_string(c.min_alt_m) +
                ")");
  }
  c.geofence_radius_m = Positive(s, "geofence_radius_m", c.geofence_radius_m);
  c.min_standoff_m = GetNumber(s, "min_standoff_m", c.min_standoff_m, kWhere);
  if (c.min_standoff_m < 0) throw Error("safety.min_standoff_m: must be >= 0");
  c.perception_timeout_s = Positive(s, "perception_timeout_s", c.perception_timeout_s);
  c.heartbeat_timeout_s = Positive(s, "heartbeat_timeout_s", c.heartbeat_timeout_s);
  c.battery_reserve_frac = GetNumber(s, "battery_reserve_frac", c.battery_reserve_frac, kWhere);
  if (c.battery_reserve_frac < 0 || c.battery_reserve_frac > 1) {
    throw Error("safety.battery_reserve_frac: must be within 0..1");
  }
  c.battery_action = GetString(s, "battery_action", c.battery_action, kWhere);
  if (c.battery_action != "return" && c.battery_action != "land" && c.battery_action != "hover") {
    throw Error("safety.battery_action: expected return, land or hover, got \"" + c.battery_action +
                "\"");
  }
  c.battery_critical_frac = GetNumber(s, "battery_critical_frac", c.battery_critical_frac, kWhere);
  if (!(c.battery_critical_frac >= 0 && c.battery_critical_frac <= c.battery_reserve_frac)) {
    throw Error("safety.battery_critical_frac: must be within 0..safety.battery_reserve_frac (" +
                std::to_string(c.battery_reserve_frac) + ")");
  }
  return c;
}

bool HasAltitude(const Telemetry& t) {
  return (t.has_gps || t.has_local) && std::isfinite(t.alt_rel_m);
}

bool HasLocalPosition(const Telemetry& t) {
  return t.has_local && std::isfinite(t.north_m) && std::isfinite(t.east_m) &&
         std::isfinite(t.yaw_rad);
}

std::string SafetyResult::Describe() const {
  static const struct {
    unsigned bit;
    const char* name;
  } kNames[] = {
      {kClampSpeed, "clamp_speed"},
      {kClampVertical, "clamp_vertical"},
      {kClampYaw, "clamp_yaw"},
      {kAltitudeFloor, "altitude_floor"},
      {kAltitudeCeiling, "altitude_ceiling"},
      {kGeofence, "geofence"},
      {kStandoff, "standoff"},
      {kStalePerception, "stale_perception"},
      {kLinkLost, "link_lost"},
      {kAbort, "abort"},
      {kBatteryLow, "battery_low"},
      {kInvalidCommand, "invalid_command"},
      {kNoAltitude, "no_altitude"},
      {kNoPosition, "no_position"},
  };
  std::string out;
  for (const auto& n : kNames) {
    if (!(flags & n.bit)) continue;
    if (!out.empty()) out += '|';
    out += n.name;
  }
  return out;
}

SafetyResult SafetyLimiter::Filter(const Command& desired, const SafetyInputs& in) const {
  SafetyResult r;
  // Watchdogs first: any of them means zero motion, whatever was asked.
  if (in.abort) r.flags |= kAbort;
  if (in.now_s - in.last_perception_s > cfg_.perception_timeout_s) r.flags |= kStalePerception;
  if (in.now_s - in.last_heartbeat_s > cfg_.heartbeat_timeout_s) r.flags |= kLinkLost;
  // Battery is the FailsafeSupervisor's alone (return / land / hold).
  if (r.flags) {
    r.cmd = Command{};
    r.hover = true;
    return r;
  }

  double f = desired.forward, l = desired.lateral;
  double v = desired.vertical, yaw = desired.yaw_rate;
  if (!std::isfinite(f) || !std::isfinite(l) || !std::isfinite(v) || !std::isfinite(yaw)) {
    // A NaN command is a bug upstream; never pass it to a vehicle.
    r.cmd = Command{};
    r.hover = true;
    r.flags |= kInvalidCommand;
    return r;
  }

  const double speed = std::hypot(f, l);
  if (speed > cfg_.max_speed_mps) {
    const double k = cfg_.max_speed_mps / speed;
    f *= k;
    l *= k;
    r.flags |= kClampSpeed;
  }
  if (std::fabs(v) > cfg_.max_vertical_mps) {
    v = std::copysign(cfg_.max_vertical_mps, v);
    r.flags |= kClampVertical;
  }
  if (std::fabs(yaw) > cfg_.max_yaw_rate_rps) {
    yaw = std::copysign(cfg_.max_yaw_rate_rps, yaw);
    r.flags |= kClampYaw;
  }

  // Altitude band: vertical is NED (+ descends). Without an altitude the
  // band cannot be kept, so no vertical motion at all.
  const double alt = in.telemetry.alt_rel_m;
  if (HasAltitude(in.telemetry)) {
    if (alt <= cfg_.min_alt_m && v > 0) {
      v = 0;
      r.flags |= kAltitudeFloor;
    }
    if (alt >= cfg_.max_alt_m && v < 0) {
      v = 0;
      r.flags |= kAltitudeCeiling;
    }
  } else {
    v = 0;
    r.flags |= kNoAltitude;
  }

  // Geofence: outside or at the edge only the inward radial part survives.
  const Telemetry& t = in.telemetry;
  if (!HasLocalPosition(t)) {
    r.flags |= kNoPosition;  // the fence is off: the supervisor holds on "lost position"
  } else {
    const double r_m = std::hypot(t.north_m, t.east_m);
    if (r_m >= cfg_.geofence_radius_m && (f != 0 || l != 0)) {
      // Inward unit vector (toward home) in the body frame.
      const double in_n = -t.north_m / r_m, in_e = -t.east_m / r_m;
      const double c = std::cos(t.yaw_rad), s = std::sin(t.yaw_rad);
      const double ux = in_n * c + in_e * s;   // forward component
      const double uy = -in_n * s + in_e * c;  // right component
      const double inward = f * ux + l * uy;
      const double nf = inward > 0 ? inward * ux : 0.0;
      const double nl = inward > 0 ? inward * uy : 0.0;
      if (std::fabs(nf - f) > 1e-9 || std::fabs(nl - l) > 1e-9) r.flags |= kGeofence;
      f = nf;
      l = nl;
    }
  }

  // Standoff: no velocity component toward an animal that is too close.
  const size_t n = std::min(in.animal_range_m.size(), in.animal_bearing_rad.size());
  if (n > 0 && cfg_.min_standoff_m > 0) {
    bool changed = false;
    // Projections for several animals can reintroduce an earlier component;
    // a few passes settle it, and if not, horizontal motion stops.
    for (int pass = 0; pass < 4; ++pass) {
      bool any = false;
      for (size_t i = 0; i < n; ++i) {
        if (!(in.animal_range_m[i] < cfg_.min_standoff_m)) continue;
        const double b = in.animal_bearing_rad[i];
        if (RemoveComponentToward(std::cos(b), std::sin(b), &f, &l)) any = changed = true;
      }
      if (!any) break;
      if (pass == 3) f = l = 0;
    }
    if (changed) r.flags |= kStandoff;
  }

  r.cmd.forward = static_cast<float>(f);
  r.cmd.lateral = static_cast<float>(l);
  r.cmd.vertical = static_cast<float>(v);
  r.cmd.yaw_rate = static_cast<float>(yaw);
  return r;
}

}  // namespace doac
