#include "vehicle/failsafe.h"

#include <cmath>
#include <cstdio>

namespace doac {
namespace {

constexpr int kN = static_cast<int>(FailsafeCondition::kCount);

std::string Seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f s", s);
  return b;
}

}  // namespace

const char* FailsafeActionName(FailsafeAction a) {
  switch (a) {
    case FailsafeAction::kContinue:
      return "continue";
    case FailsafeAction::kHold:
      return "hold";
    case FailsafeAction::kReturn:
      return "return";
    case FailsafeAction::kLand:
      return "land";
  }
  return "?";
}

const char* FailsafeConditionName(FailsafeCondition c) {
  switch (c) {
    case FailsafeCondition::kStalePerception:
      return "stale_perception";
    case FailsafeCondition::kLostHeartbeat:
      return "lost_heartbeat";
    case FailsafeCondition::kVideoError:
      return "video_error";
    case FailsafeCondition::kVideoStall:
      return "video_stall";
    case FailsafeCondition::kBatteryLow:
      return "battery_low";
    case FailsafeCondition::kBatteryCritical:
      return "battery_critical";
    case FailsafeCondition::kGeofence:
      return "geofence";
    case FailsafeCondition::kOperatorAbort:
      return "operator_abort";
    case FailsafeCondition::kPilotTakeover:
      return "pilot_takeover";
    case FailsafeCondition::kLostPosition:
      return "lost_position";
    case FailsafeCondition::kSinkError:
      return "sink_error";
    case FailsafeCondition::kControlError:
      return "control_error";
    case FailsafeCondition::kReturnRefused:
      return "return_refused";
    case FailsafeCondition::kCount:
      break;
  }
  return "none";
}

FailsafeConfig FailsafeFromSafety(const SafetyConfig& s) {
  FailsafeConfig c;
  c.perception_timeout_s = s.perception_timeout_s;
  c.heartbeat_timeout_s = s.heartbeat_timeout_s;
  c.battery_low_frac = s.battery_reserve_frac;
  c.battery_critical_frac = s.battery_critical_frac;
  c.battery_low_action = s.battery_action == "land"    ? FailsafeAction::kLand
                         : s.battery_action == "hover" ? FailsafeAction::kHold
                                                       : FailsafeAction::kReturn;
  c.geofence_radius_m = s.geofence_radius_m;
  return c;
}

bool FailsafeDecision::Active(FailsafeCondition c) const {
  for (FailsafeCondition a : active) {
    if (a == c) return true;
  }
  return false;
}

std::string FailsafeDecision::Describe() const {
  if (!may_command) return "yield: pilot_takeover (" + message + ")";
  if (action == FailsafeAction::kContinue) return "continue";
  return std::string(FailsafeActionName(action)) + ": " + FailsafeConditionName(cause) +
         (message.empty() ? "" : " (" + message + ")");
}

std::string FailsafeEvent::ToLine() const {
  char t_s[32];
  std::snprintf(t_s, sizeof t_s, "%.3f", t);
  std::string out = t_s;
  switch (kind) {
    case kRaised:
      out += " raised ";
      break;
    case kCleared:
      out += " cleared ";
      break;
    case kAction:
      out += std::string(" action ") + (may_command ? FailsafeActionName(action) : "yield") + "<-" +
             FailsafeActionName(previous) + " cause=";
      break;
  }
  out += FailsafeConditionName(condition);
  if (!message.empty()) out += " " + message;
  return out;
}

FailsafeSupervisor::FailsafeSupervisor(const FailsafeConfig& cfg, FailsafeLog log)
    : cfg_(cfg), log_(std::move(log)) {}

FailsafeAction FailsafeSupervisor::ActionOf(FailsafeCondition c) const {
  switch (c) {
    case FailsafeCondition::kBatteryLow:
      return cfg_.battery_low_action;
    case FailsafeCondition::kBatteryCritical:
    case FailsafeCondition::kReturnRefused:
      return FailsafeAction::kLand;
    case FailsafeCondition::kGeofence:
      return FailsafeAction::kReturn;
    case FailsafeCondition::kPilotTakeover:  // yields instead (may_command)
    case FailsafeCondition::kCount:
      return FailsafeAction::kContinue;
    default:
      return FailsafeAction::kHold;
  }
}

void FailsafeSupervisor::Set(FailsafeCondition c, bool on, double now, const std::string& message,
                             std::vector<FailsafeEvent>* events) {
  State& s = state_[static_cast<int>(c)];
  if (s.active == on) {
    if (on) s.message = message;  // the newest detail, not logged again
    return;
  }
  s.active = on;
  s.since_s = now;
  if (on) s.message = message;
  FailsafeEvent e;
  e.t = now;
  e.kind = on ? FailsafeEvent::kRaised : FailsafeEvent::kCleared;
  e.condition = c;
  e.message = message;
  events->push_back(std::move(e));
}

void FailsafeSupervisor::Report(FailsafeCondition c, const std::string& message) {
  if (c != FailsafeCondition::kVideoError && c != FailsafeCondition::kSinkError &&
      c != FailsafeCondition::kControlError) {
    return;
  }
  std::lock_guard<std::mutex> lock(mu_);
  pending_.push_back({c, message});
}

void FailsafeSupervisor::OnCommandResult(FailsafeAction action, const VehicleResult& r) {
  if (action != FailsafeAction::kReturn || r.ok()) return;
  std::lock_guard<std::mutex> lock(mu_);
  pending_.push_back({FailsafeCondition::kReturnRefused, r.ToString()});
}

void FailsafeSupervisor::Reengage() {
  std::lock_guard<std::mutex> lock(mu_);
  reengage_ = true;
}

FailsafeDecision FailsafeSupervisor::last() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_;
}

FailsafeDecision FailsafeSupervisor::Update(const FailsafeInputs& in) {
  std::vector<Pending> pending;
  bool reengage;
  FailsafeDecision prev;
  {
    std::lock_guard<std::mutex> lock(mu_);
    pending.swap(pending_);
    reengage = reengage_;
    reengage_ = false;
    prev = last_;
  }
  const double now = in.now_s;
  std::vector<FailsafeEvent> events;
  auto active = [&](FailsafeCondition c) { return state_[static_cast<int>(c)].active; };

  // Reported conditions: raised now, cleared by their own rules below.
  for (const Pending& p : pending) {
    // A second video error while active refreshes the frame mark.
    if (p.c == FailsafeCondition::kVideoError) video_error_frame_s_ = in.last_frame_s;
    Set(p.c, true, now, p.message, &events);
  }
  if (active(FailsafeCondition::kVideoError) && in.last_frame_s > video_error_frame_s_) {
    Set(FailsafeCondition::kVideoError, false, now, "a frame arrived", &events);
  }

  // Stale perception: clears on the next processed frame.
  const double perception_age = now - in.last_perception_s;
  Set(FailsafeCondition::kStalePerception,
      in.watch_perception && perception_age > cfg_.perception_timeout_s, now,
      in.watch_perception && perception_age > cfg_.perception_timeout_s
          ? "no processed frame for " + Seconds(perception_age)
          : "a processed frame arrived",
      &events);

  // Video stall: clears on the next frame.
  const double frame_age = now - in.last_frame_s;
  const bool stalled = in.watch_video && frame_age > cfg_.video_stall_s;
  Set(FailsafeCondition::kVideoStall, stalled, now,
      stalled ? "no video frame for " + Seconds(frame_age) : "a video frame arrived", &events);

  // Lost heartbeat: clears after link_regain_s of fresh heartbeats.
  const double hb_age = now - in.last_heartbeat_s;
  if (hb_age > cfg_.heartbeat_timeout_s) {
    heartbeat_fresh_since_ = -1;
    Set(FailsafeCondition::kLostHeartbeat, true, now,
        in.last_heartbeat_s < -1e8 ? "no heartbeat yet" : "no heartbeat for " + Seconds(hb_age),
        &events);
  } else if (active(FailsafeCondition::kLostHeartbeat)) {
    if (heartbeat_fresh_since_ < 0) heartbeat_fresh_since_ = now;
    if (now - heartbeat_fresh_since_ >= cfg_.link_regain_s) {
      Set(FailsafeCondition::kLostHeartbeat, false, now,
          "heartbeats back for " + Seconds(now - heartbeat_fresh_since_), &events);
    }
  }

  // Battery: latched.
  const double batt = in.telemetry.battery_frac;
  if (std::isfinite(batt)) {
    char b[64];
    std::snprintf(b, sizeof b, "battery %.0f %%", 100 * batt);
    if (batt < cfg_.battery_critical_frac) {
      Set(FailsafeCondition::kBatteryCritical, true, now, b, &events);
    }
    if (batt < cfg_.battery_low_frac) Set(FailsafeCondition::kBatteryLow, true, now, b, &events);
  }

  // Position: the geofence needs it (latched breach); without it or without
  // altitude the range estimate, the altitude band and the fence are off.
  const Telemetry& t = in.telemetry;
  const bool has_pos = HasLocalPosition(t), has_alt = HasAltitude(t);
  Set(FailsafeCondition::kLostPosition, !has_pos || !has_alt, now,
      !has_alt   ? "no altitude: range estimate and altitude band off"
      : !has_pos ? "no local position: geofence off"
                 : "position and altitude back",
      &events);
  if (has_pos) {
    const double r = std::hypot(t.north_m, t.east_m);
    if (r > cfg_.geofence_radius_m + cfg_.geofence_margin_m) {
      char b[96];
      std::snprintf(b, sizeof b, "%.1f m from home (fence %.0f m + %.0f m)", r,
                    cfg_.geofence_radius_m, cfg_.geofence_margin_m);
      Set(FailsafeCondition::kGeofence, true, now, b, &events);
    }
  }

  Set(FailsafeCondition::kOperatorAbort, in.operator_abort, now,
      in.operator_abort ? "operator abort" : "operator abort cleared", &events);

  // Pilot takeover: the control mode was seen and is gone, and doac did not
  // hand the vehicle to the autopilot itself (return / land). Latched.
  if (reengage && active(FailsafeCondition::kPilotTakeover)) {
    Set(FailsafeCondition::kPilotTakeover, false, now, "re-engaged by the operator", &events);
    seen_in_control_ = false;
  }
  const bool own_handoff = prev.action >= FailsafeAction::kReturn;
  if (in.in_control) {
    seen_in_control_ = true;
  } else if (seen_in_control_ && !own_handoff) {
    Set(FailsafeCondition::kPilotTakeover, true, now,
        "the autopilot left the control mode" + (in.mode.empty() ? "" : " (now " + in.mode + ")"),
        &events);
  }

  // One decision by precedence; ties go to the earlier condition.
  FailsafeDecision d;
  for (int i = 0; i < kN; ++i) {
    const auto c = static_cast<FailsafeCondition>(i);
    if (!state_[i].active) continue;
    d.active.push_back(c);
    if (c == FailsafeCondition::kPilotTakeover) {
      d.may_command = false;
      continue;
    }
    const FailsafeAction a = ActionOf(c);
    if (a > d.action) {
      d.action = a;
      d.cause = c;
    }
  }
  if (!d.may_command) {
    d.message = state_[static_cast<int>(FailsafeCondition::kPilotTakeover)].message;
  } else if (d.cause != FailsafeCondition::kCount) {
    d.message = state_[static_cast<int>(d.cause)].message;
  }
  if (d.action != prev.action || d.may_command != prev.may_command) {
    FailsafeEvent e;
    e.t = now;
    e.kind = FailsafeEvent::kAction;
    e.action = d.action;
    e.previous = prev.action;
    e.may_command = d.may_command;
    e.condition = d.may_command ? d.cause : FailsafeCondition::kPilotTakeover;
    e.message = d.message;
    events.push_back(std::move(e));
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    last_ = d;
  }
  if (log_) {
    for (const FailsafeEvent& e : events) log_(e);
  }
  return d;
}

}  // namespace doac
