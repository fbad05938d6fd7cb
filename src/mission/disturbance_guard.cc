#include "mission/disturbance_guard.h"

#include <cstdio>

#include "core/error.h"

namespace doac {

GuardConfig GuardConfigFromConfig(const Json& config) {
  const Json& m = GetSection(config, "mission", "");
  const Json& s = GetSection(m, "guard", "mission");
  const std::string w = "mission.guard";
  GuardConfig c;
  c.enabled = GetBool(s, "enabled", c.enabled, w);
  c.flee_bl_s = GetNumber(s, "flee_bl_s", c.flee_bl_s, w);
  c.group_fraction = GetNumber(s, "group_fraction", c.group_fraction, w);
  c.min_group = GetInt(s, "min_group", c.min_group, w);
  c.min_fleeing = GetInt(s, "min_fleeing", c.min_fleeing, w);
  c.min_track_hits = GetInt(s, "min_track_hits", c.min_track_hits, w);
  c.calm_s = GetNumber(s, "calm_s", c.calm_s, w);
  c.action = GetString(s, "action", c.action, w);
  c.backoff_mps = GetNumber(s, "backoff_mps", c.backoff_mps, w);
  c.backoff_s = GetNumber(s, "backoff_s", c.backoff_s, w);
  if (!(c.flee_bl_s > 0)) throw Error(w + ".flee_bl_s: must be positive");
  if (!(c.group_fraction > 0 && c.group_fraction <= 1)) {
    throw Error(w + ".group_fraction: must be in (0, 1]");
  }
  if (c.min_group < 1) throw Error(w + ".min_group: must be at least 1");
  if (c.min_fleeing < 1) throw Error(w + ".min_fleeing: must be at least 1");
  if (c.calm_s < 0 || c.backoff_s < 0 || c.backoff_mps < 0) {
    throw Error(w + ": calm_s, backoff_s and backoff_mps must not be negative");
  }
  if (c.action != "hold" && c.action != "back_off") {
    throw Error(w + ".action: expected hold or back_off, got \"" + c.action + "\"");
  }
  return c;
}

GuardVerdict DisturbanceGuard::Update(double t, double target_bl_s,
                                      const std::vector<double>& group_bl_s) {
  GuardVerdict v;
  if (!cfg_.enabled) return v;
  int fast = 0;
  for (double s : group_bl_s) fast += s > cfg_.flee_bl_s ? 1 : 0;
  const int n = static_cast<int>(group_bl_s.size());
  char buf[96];
  bool alarm = false;
  if (target_bl_s > cfg_.flee_bl_s) {
    alarm = true;
    std::snprintf(buf, sizeof buf, "target fleeing %.1f BL/s", target_bl_s);
  } else if (n >= cfg_.min_group && fast >= cfg_.min_fleeing && fast >= cfg_.group_fraction * n) {
    alarm = true;
    std::snprintf(buf, sizeof buf, "group fleeing %d/%d", fast, n);
  }
  if (alarm) {
    if (!active_) trip_t_ = t;
    active_ = true;
    alarm_t_ = t;
    v.reason = buf;
  } else if (active_) {
    const double calm = t - alarm_t_;
    if (calm >= cfg_.calm_s) {
      active_ = false;
      return v;
    }
    std::snprintf(buf, sizeof buf, "calming %.1f/%.0f s", calm, cfg_.calm_s);
    v.reason = buf;
  } else {
    return v;
  }
  v.active = true;
  if (cfg_.action == "back_off" && t - trip_t_ < cfg_.backoff_s) {
    v.cmd.forward = -static_cast<float>(cfg_.backoff_mps);
  }
  return v;
}

}  // namespace doac
