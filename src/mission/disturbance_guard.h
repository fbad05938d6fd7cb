// The disturbance guard: animals that start moving fast are reacting to the
// drone (or to something else; either way this is no time to close in).
// Speed comes from the tracks' Kalman velocities with the drone's own motion
// removed, in body lengths per second so it means the same at any distance.
// When the target, or a share of the group, moves faster than the flee
// threshold, the guard trips: the controller stops approaching and holds (or
// backs off for a while), and only resumes after a calm period.
#ifndef DOAC_MISSION_DISTURBANCE_GUARD_H_
#define DOAC_MISSION_DISTURBANCE_GUARD_H_

#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"

namespace doac {

struct GuardConfig {
  bool enabled = true;
  double flee_bl_s = 1.0;       // body lengths per second that count as fleeing
  double group_fraction = 0.5;  // share of the group moving that fast
  int min_group = 2;            // group rule needs at least this many tracks
  int min_fleeing = 2;          // ...and at least this many of them fast (one noisy box is no herd)
  int min_track_hits = 5;       // ignore young tracks (velocity not settled)
  double calm_s = 10.0;         // all calm this long before approaching again
  std::string action = "hold";  // "hold" or "back_off"
  double backoff_mps = 1.0;     // speed of backing off
  double backoff_s = 3.0;       // how long to back off after a trip
};
GuardConfig GuardConfigFromConfig(const Json& config);  // mission.guard

struct GuardVerdict {
  bool active = false;  // approaching is suspended
  Command cmd;          // what to fly while active (hold or back off)
  std::string reason;   // "target fleeing 1.8 BL/s", "group fleeing 3/4", "calming 4.2 s"
};

class DisturbanceGuard {
 public:
  explicit DisturbanceGuard(const GuardConfig& cfg = GuardConfig()) : cfg_(cfg) {}
  // One frame: the target's speed (negative = no target) and the speeds of
  // the group's tracks (BL/s), at time t.
  GuardVerdict Update(double t, double target_bl_s, const std::vector<double>& group_bl_s);
  bool active() const { return active_; }

 private:
  GuardConfig cfg_;
  bool active_ = false;
  double trip_t_ = 0;   // when it last tripped (start of the current episode)
  double alarm_t_ = 0;  // newest frame with fast motion
};

}  // namespace doac

#endif  // DOAC_MISSION_DISTURBANCE_GUARD_H_
