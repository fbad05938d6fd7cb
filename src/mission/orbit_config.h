// Gains and limits of the orbit profile (section mission.orbit). SI units:
// metres, seconds, m/s, rad/s. Every value can be tuned from the YAML or
// with --set mission.orbit.KEY=VALUE, no code change.
#ifndef DOAC_MISSION_ORBIT_CONFIG_H_
#define DOAC_MISSION_ORBIT_CONFIG_H_

#include "core/config.h"
#include "core/types.h"

namespace doac {

struct OrbitConfig {
  // Distances (camera to animal, estimated from the box; range_estimate.h).
  double standoff_m = 12.0;      // never closer; also the approach floor
  double orbit_radius_m = 20.0;  // orient by circling at this distance (>= standoff)
  // Speeds.
  double orbit_speed_mps = 1.5;   // sideways speed while circling
  double max_forward_mps = 2.0;   // approach speed far from the goal
  double min_approach_mps = 0.3;  // approach speed just short of the goal
  double max_backoff_mps = 1.0;   // reversing (inside the standoff, guard)
  double max_lateral_mps = 2.0;
  double max_speed_mps = 3.0;  // horizontal speed, all components together
  double max_yaw_rate_rps = 0.5;
  // Gains.
  double yaw_gain = 1.5;       // rad/s of yaw per rad of bearing error (centring)
  double range_gain = 0.3;     // m/s per m of distance error while circling
  double standoff_gain = 0.5;  // m/s per m left before the standoff (braking)
  double slow_zone = 0.5;      // approach slows over the last half of the size gap
  // Height (needs telemetry: alt_rel_m). From high up the camera-to-animal
  // distance never drops below the altitude, so approaching also descends.
  double approach_alt_m = 14.0;  // descend toward this height while approaching; 0 = off
  double max_vertical_mps = 1.0;
  double vertical_gain = 0.5;  // m/s per m above approach_alt_m
  // Mission.
  double target_timeout_s = 120;   // give up on one animal after this long
  bool capture_on_timeout = true;  // keep a best-effort picture when the flank is seen
  double lost_timeout_s = 3.0;     // a lost target is given up after this long
  int max_captures = 0;            // stop after this many captures; 0 = every animal
  // Search when nothing is tracked.
  double search_yaw_rate_rps = 0.2;
  double search_climb_mps = 0.0;   // climb while searching (0 = keep altitude)
  double search_max_alt_m = 40.0;  // ...up to this height above ground (needs telemetry)
  // Front/back tie breaking (orbit_direction.h).
  double tilt_margin = 0.05;
  double motion_min_bl_s = 0.2;
  int default_direction = 1;  // +1: first orbit to the right, -1: left
  // Framing. A box cut by the frame edge loses part of the animal (a
  // giraffe's head above a pitched-down camera), so a capture needs the box
  // this share of the frame's shorter side clear of every edge; a box near
  // the top or bottom edge is brought back by climbing or descending
  // (needs telemetry), and one filling more than frame_fill_max of the
  // frame's width or height makes the drone back off.
  double edge_margin_frac = 0.03;
  double frame_fill_max = 0.85;
  // Circle no closer than where the animal (species size) fills this share
  // of the frame's height or width: tall animals are circled farther out.
  double orbit_fill = 0.6;
};
OrbitConfig OrbitConfigFromConfig(const Json& config);

// The horizontal speed of `cmd` scaled into max_speed_mps and every
// component clamped to its limit.
Command LimitCommand(const Command& cmd, const OrbitConfig& c);

}  // namespace doac

#endif  // DOAC_MISSION_ORBIT_CONFIG_H_
