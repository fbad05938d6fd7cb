#include "mission/orbit_config.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/types.h"

namespace doac {

OrbitConfig OrbitConfigFromConfig(const Json& config) {
  const Json& m = GetSection(config, "mission", "");
  const Json& s = GetSection(m, "orbit", "mission");
  const std::string w = "mission.orbit";
  OrbitConfig c;
  auto num = [&](const char* k, double* v) { *v = GetNumber(s, k, *v, w); };
  num("standoff_m", &c.standoff_m);
  num("orbit_radius_m", &c.orbit_radius_m);
  num("orbit_speed_mps", &c.orbit_speed_mps);
  num("max_forward_mps", &c.max_forward_mps);
  num("min_approach_mps", &c.min_approach_mps);
  num("max_backoff_mps", &c.max_backoff_mps);
  num("max_lateral_mps", &c.max_lateral_mps);
  num("max_speed_mps", &c.max_speed_mps);
  num("max_yaw_rate_rps", &c.max_yaw_rate_rps);
  num("yaw_gain", &c.yaw_gain);
  num("range_gain", &c.range_gain);
  num("standoff_gain", &c.standoff_gain);
  num("slow_zone", &c.slow_zone);
  num("approach_alt_m", &c.approach_alt_m);
  num("max_vertical_mps", &c.max_vertical_mps);
  num("vertical_gain", &c.vertical_gain);
  num("target_timeout_s", &c.target_timeout_s);
  num("lost_timeout_s", &c.lost_timeout_s);
  num("search_yaw_rate_rps", &c.search_yaw_rate_rps);
  num("search_climb_mps", &c.search_climb_mps);
  num("search_max_alt_m", &c.search_max_alt_m);
  num("tilt_margin", &c.tilt_margin);
  num("motion_min_bl_s", &c.motion_min_bl_s);
  num("edge_margin_frac", &c.edge_margin_frac);
  num("frame_fill_max", &c.frame_fill_max);
  num("orbit_fill", &c.orbit_fill);
  c.capture_on_timeout = GetBool(s, "capture_on_timeout", c.capture_on_timeout, w);
  c.max_captures = GetInt(s, "max_captures", c.max_captures, w);
  c.default_direction = GetInt(s, "default_direction", c.default_direction, w);
  if (!(c.standoff_m > 0)) throw Error(w + ".standoff_m: must be positive");
  if (c.orbit_radius_m < c.standoff_m) {
    throw Error(w + ".orbit_radius_m: must not be less than standoff_m");
  }
  for (double v : {c.orbit_speed_mps, c.max_forward_mps, c.min_approach_mps, c.max_backoff_mps,
                   c.max_lateral_mps, c.max_speed_mps, c.max_yaw_rate_rps, c.search_climb_mps,
                   c.approach_alt_m, c.max_vertical_mps, c.vertical_gain}) {
    if (!(v >= 0)) throw Error(w + ": speeds and rates must not be negative");
  }
  if (c.min_approach_mps > c.max_forward_mps) {
    throw Error(w + ".min_approach_mps: must not exceed max_forward_mps");
  }
  if (!(c.slow_zone > 0 && c.slow_zone <= 1)) throw Error(w + ".slow_zone: must be in (0, 1]");
  if (!(c.target_timeout_s > 0)) throw Error(w + ".target_timeout_s: must be positive");
  if (c.default_direction != 1 && c.default_direction != -1) {
    throw Error(w + ".default_direction: must be 1 or -1");
  }
  if (c.max_captures < 0) throw Error(w + ".max_captures: must not be negative");
  if (!(c.edge_margin_frac >= 0 && c.edge_margin_frac < 0.25)) {
    throw Error(w + ".edge_margin_frac: must be in [0, 0.25)");
  }
  if (!(c.frame_fill_max > 0 && c.frame_fill_max <= 1)) {
    throw Error(w + ".frame_fill_max: must be in (0, 1]");
  }
  if (!(c.orbit_fill > 0 && c.orbit_fill <= 1)) throw Error(w + ".orbit_fill: must be in (0, 1]");
  return c;
}

Command LimitCommand(const Command& in, const OrbitConfig& c) {
  Command out = in;
  out.forward = std::clamp(out.forward, -static_cast<float>(c.max_backoff_mps),
                           static_cast<float>(c.max_forward_mps));
  const float lat = static_cast<float>(c.max_lateral_mps);
  out.lateral = std::clamp(out.lateral, -lat, lat);
  const float vert = static_cast<float>(c.max_vertical_mps);
  out.vertical = std::clamp(out.vertical, -vert, vert);
  const float yaw = static_cast<float>(c.max_yaw_rate_rps);
  out.yaw_rate = std::clamp(out.yaw_rate, -yaw, yaw);
  const double v = std::hypot(out.forward, out.lateral);
  if (v > c.max_speed_mps && v > 0) {
    const float k = static_cast<float>(c.max_speed_mps / v);
    out.forward *= k;
    out.lateral *= k;
  }
  return out;
}

}  // namespace doac
