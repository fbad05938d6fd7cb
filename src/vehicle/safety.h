// The one place flight limits are enforced. Every command to every vehicle
// (simulated or real) passes through SafetyLimiter::Filter: speed, yaw-rate,
// altitude band, geofence and standoff from animals, plus the watchdogs that
// turn stale perception, a lost link or an operator abort into a hover.
#ifndef DOAC_VEHICLE_SAFETY_H_
#define DOAC_VEHICLE_SAFETY_H_

#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"

namespace doac {

struct SafetyConfig {
  double max_speed_mps = 3.0;  // horizontal speed
  double max_vertical_mps = 1.0;
  double max_yaw_rate_rps = 0.6;  // rad/s
  double min_alt_m = 8.0;         // altitude band above ground
  double max_alt_m = 60.0;
  double geofence_radius_m = 300.0;  // around the home point (local origin)
  double min_standoff_m = 10.0;      // never closer to an animal than this
  double perception_timeout_s = 0.5;
  double heartbeat_timeout_s = 1.5;
  double battery_reserve_frac = 0.2;      // below this: battery_action
  std::string battery_action = "return";  // "return", "land" or "hover"
  double battery_critical_frac = 0.1;     // below this: land (FailsafeSupervisor)
};
// Reads section "safety" with the defaults above. Throws doac::Error.
SafetyConfig SafetyFromConfig(const Json& config);

// Why the limiter changed a command (bit flags, several may hold).
enum SafetyFlag : unsigned {
  kSafeOk = 0,
  kClampSpeed = 1u << 0,
  kClampVertical = 1u << 1,
  kClampYaw = 1u << 2,
  kAltitudeFloor = 1u << 3,
  kAltitudeCeiling = 1u << 4,
  kGeofence = 1u << 5,
  kStandoff = 1u << 6,
  kStalePerception = 1u << 7,
  kLinkLost = 1u << 8,
  kAbort = 1u << 9,
  kBatteryLow = 1u << 10,      // no longer raised: battery is the FailsafeSupervisor's
  kInvalidCommand = 1u << 11,  // a non-finite command (a bug upstream): hover
  kNoAltitude = 1u << 12,      // altitude unknown: band off, vertical motion blocked
  kNoPosition = 1u << 13,      // local position unknown: geofence off
};

// True when the telemetry carries a usable altitude above ground (the
// altitude band, the range estimate and take-off need it).
bool HasAltitude(const Telemetry& t);
// True when the telemetry carries a usable local position and heading (the
// geofence needs them).
bool HasLocalPosition(const Telemetry& t);

// What the limiter knows about the world at the time of a command.
struct SafetyInputs {
  double now_s = 0;
  Telemetry telemetry;              // vehicle position, altitude, yaw, battery
  double last_perception_s = -1e9;  // time of the newest processed frame
  double last_heartbeat_s = -1e9;   // time of the newest vehicle heartbeat
  // Estimated horizontal distance (m) and bearing relative to the nose (rad,
  // clockwise positive) of each animal in view; empty when none is known.
  std::vector<double> animal_range_m;
  std::vector<double> animal_bearing_rad;
  bool abort = false;
};

struct SafetyResult {
  Command cmd;                   // the command that may be sent
  unsigned flags = 0;            // SafetyFlag bits
  bool hover = false;            // true when a watchdog forced zero motion
  std::string Describe() const;  // "clamp_speed|standoff", "" when ok
};

class SafetyLimiter {
 public:
  explicit SafetyLimiter(const SafetyConfig& cfg) : cfg_(cfg) {}
  SafetyResult Filter(const Command& desired, const SafetyInputs& in) const;
  const SafetyConfig& config() const { return cfg_; }

 private:
  SafetyConfig cfg_;
};

}  // namespace doac

#endif  // DOAC_VEHICLE_SAFETY_H_
