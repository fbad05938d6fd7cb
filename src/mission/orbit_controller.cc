#include "mission/orbit_controller.h"

#include <algorithm>
#include <cmath>

#include "mission/orbit_direction.h"
#include "tracking/target_select.h"

namespace doac {

OrbitController::OrbitController(const Json& config)
    : cfg_(OrbitConfigFromConfig(config)),
      guard_cfg_(GuardConfigFromConfig(config)),
      scene_(config),
      goals_(FlankBurstConfigFromConfig(config)),
      guard_(guard_cfg_),
      dir_(cfg_.default_direction) {}

void OrbitController::Search(ControlOutput* out) const {
  out->state = MissionState::kSearch;
  out->cmd.yaw_rate = static_cast<float>(cfg_.search_yaw_rate_rps);
  const auto& tel = scene_.frame().telemetry;
  if (cfg_.search_climb_mps > 0 && tel && tel->alt_rel_m < cfg_.search_max_alt_m) {
    out->cmd.vertical = -static_cast<float>(cfg_.search_climb_mps);  // +down
  }
  out->note = "search";
}

bool OrbitController::PickTarget(double t) {
  const Track* next =
      LargestTrack(scene_.tracks(), [&](const Track& tr) { return !scene_.IsDone(tr.id); });
  if (!next) return false;
  target_ = next->id;
  target_start_t_ = t;
  approaching_ = false;
  return true;
}

void OrbitController::Release(bool done) {
  if (done && target_ >= 0) scene_.MarkDone(target_);
  target_ = -1;
  approaching_ = false;
}

float OrbitController::StandoffLimited(float forward, double range) const {
  if (!std::isfinite(range)) return forward;
  const double room = range - cfg_.standoff_m;
  if (room <= 0) {
    // Inside the standoff: back out.
    return -static_cast<float>(std::min(cfg_.max_backoff_mps, cfg_.standoff_gain * -room));
  }
  return std::min(forward, static_cast<float>(cfg_.standoff_gain * room));
}

void OrbitController::Orient(const Track& t, double range, double bearing, ControlOutput* out) {
  out->state = MissionState::kOrient;
  const float centre = static_cast<float>(cfg_.yaw_gain * bearing);
  const PoseFusion* f = scene_.Fusion(t.id);
  if (!f || f->count() < scene_.pose_config().min_obs) {
    out->cmd.yaw_rate = centre;
    out->note = "assessing pose";
    return;
  }
  const SpeciesProfile s = Aim(t);
  const Pose seen = f->best();
  OrbitPlan plan = PlanOrbit(seen, s.surfaces);
  if (plan.tie) {
    plan.direction = BreakTie(seen, f->probs(), cfg_.tilt_margin, scene_.ImageVxBL(t),
                              cfg_.motion_min_bl_s, dir_);
  }
  // Hold distance at the orbit radius (never inside the standoff).
  const double radius = OrbitRadius(t);
  float forward = 0;
  if (std::isfinite(range)) {
    forward = static_cast<float>(cfg_.range_gain * (range - radius));
    forward = StandoffLimited(forward, range);
  }
  out->cmd.forward = forward;
  FrameVertically(scene_.ControlBox(t), range, out);
  if (plan.direction == 0) {
    // The best pose is wanted but not yet confident: watch, centred.
    out->cmd.yaw_rate = centre;
    out->note = "confirming surface";
    return;
  }
  dir_ = plan.direction;
  const double v = cfg_.orbit_speed_mps;
  out->cmd.lateral = static_cast<float>(dir_ * v);
  // Sliding right around an animal ahead turns it to the left of the nose:
  // yaw left at v/R to keep it centred, plus feedback on the bearing.
  const double r = std::isfinite(range) ? std::max(range, cfg_.standoff_m) : radius;
  out->cmd.yaw_rate = static_cast<float>(-dir_ * v / r) + centre;
  out->note = dir_ > 0 ? "orbit right" : "orbit left";
}

void OrbitController::Approach(const Track& t, double range, double bearing, ControlOutput* out) {
  out->state = MissionState::kApproach;
  const CaptureCriteria& k = scene_.criteria();
  const Box b = scene_.ControlBox(t);
  // Progress toward the capture size; 1 = there.
  const double progress = std::min(b.w() / k.NeedW(), b.h() / k.NeedH());
  const double gap = 1.0 - progress;
  float forward = 0;
  if (gap > 0) {
    const double v = cfg_.max_forward_mps * std::min(1.0, gap / cfg_.slow_zone);
    forward = static_cast<float>(std::max(v, cfg_.min_approach_mps));
  }
  if (FillsFrame(b)) forward = -static_cast<float>(cfg_.max_backoff_mps);
  const float limited = StandoffLimited(forward, range);
  out->cmd.forward = limited;
  out->cmd.yaw_rate = static_cast<float>(cfg_.yaw_gain * bearing);
  out->note = forward < 0         ? "approach: filling the frame"
              : limited < forward ? "approach: at standoff"
                                  : "approach";
  const auto& tel = scene_.frame().telemetry;
  if (cfg_.approach_alt_m > 0 && tel && gap > 0 && tel->alt_rel_m > cfg_.approach_alt_m) {
    out->cmd.vertical =  // +down
        static_cast<float>(cfg_.vertical_gain * (tel->alt_rel_m - cfg_.approach_alt_m));
  }
  FrameVertically(b, range, out);
}

SpeciesProfile OrbitController::Aim(const Track& t) const {
  const SpeciesProfile& s = scene_.SpeciesOf(t);
  return s.WithGoals(goals_.Goals(t.id, s));
}

bool OrbitController::Framed(const Box& b) const {
  const FrameInput& f = scene_.frame();
  const double m = cfg_.edge_margin_frac * std::min(f.width, f.height);
  return b.x1 >= m && b.y1 >= m && b.x2 <= f.width - m && b.y2 <= f.height - m;
}

bool OrbitController::FillsFrame(const Box& b) const {
  const FrameInput& f = scene_.frame();
  return b.w() > cfg_.frame_fill_max * f.width || b.h() > cfg_.frame_fill_max * f.height;
}

void OrbitController::FrameVertically(const Box& b, double range, ControlOutput* out) const {
  const FrameInput& f = scene_.frame();
  if (!f.telemetry || f.height <= 0) return;
  // Twice the capture margin: correct before the edge is reached.
  const double m = 2 * cfg_.edge_margin_frac * std::min(f.width, f.height);
  if (b.y1 > m && b.y2 < f.height - m) return;
  // The camera looks down at a fixed pitch: climbing moves the animal down
  // the image, descending moves it up. Centre it (+down is descend).
  const double below = (b.cy() - 0.5 * f.height) / scene_.focal_px();
  const double r = std::isfinite(range) ? range : cfg_.orbit_radius_m;
  out->cmd.vertical = static_cast<float>(cfg_.vertical_gain * r * below);
}

double OrbitController::OrbitRadius(const Track& t) const {
  const SpeciesProfile& s = scene_.SpeciesOf(t);
  const FrameInput& f = scene_.frame();
  double fit = 0;
  if (f.width > 0 && f.height > 0) {
    fit = std::max(scene_.focal_px() * s.body_height_m / (cfg_.orbit_fill * f.height),
                   scene_.focal_px() * s.body_length_m / (cfg_.orbit_fill * f.width));
  }
  return std::max({cfg_.orbit_radius_m, cfg_.standoff_m, fit});
}

void OrbitController::CaptureFlank(const Track& t, const std::string& reason, double time,
                                   ControlOutput* out) {
  out->capture = scene_.MakeCapture(t, reason);
  out->state = MissionState::kCapture;
  out->cmd = Command();
  out->note = "capture: " + reason;
  ++captures_;
  goals_.Captured(t.id, out->capture->pose, time);
  if (reason == "timeout_best_effort") goals_.Finish(t.id);
  if (!goals_.InBurst(t.id)) FlankDone(t, time);
  if (cfg_.max_captures > 0 && captures_ >= cfg_.max_captures) done_ = true;
}

void OrbitController::FlankDone(const Track& t, double time) {
  if (goals_.Complete(t.id, scene_.SpeciesOf(t))) {
    Release(true);
    return;
  }
  // On around the same animal to the missing flank, with a fresh timeout.
  target_start_t_ = time;
  approaching_ = false;
}

void OrbitController::Pursue(const Track& tr, double t, ControlOutput* out) {
  const SpeciesProfile aim = Aim(tr);
  std::string reason = goals_.Ready(tr.id, t) ? scene_.CaptureReason(tr, aim) : "";
  if (!reason.empty() && !Framed(tr.det.box)) reason.clear();
  const PoseFusion* f = scene_.Fusion(tr.id);
  const bool gate = f && SurfaceGate(*f, aim, scene_.pose_config(), approaching_);
  if (!reason.empty()) {
    CaptureFlank(tr, reason, t, out);
  } else if (goals_.InBurst(tr.id)) {
    // Between the frames of a burst: hold the view.
    approaching_ = true;
    Approach(tr, out->target_range_m, out->target_bearing_rad, out);
  } else if (t - target_start_t_ > cfg_.target_timeout_s) {
    if (gate && cfg_.capture_on_timeout && Framed(tr.det.box)) {
      CaptureFlank(tr, "timeout_best_effort", t, out);
    } else {
      Release(true);
      out->state = MissionState::kSearch;
      out->note = "timeout: next animal";
    }
  } else if (gate) {
    approaching_ = true;
    Approach(tr, out->target_range_m, out->target_bearing_rad, out);
  } else {
    approaching_ = false;
    Orient(tr, out->target_range_m, out->target_bearing_rad, out);
  }
}

ControlOutput OrbitController::Step(const FrameInput& frame) {
  ControlOutput out;
  if (done_) {
    out.state = MissionState::kDone;
    out.note = "done";
    last_cmd_ = Command();
    return out;
  }
  scene_.Update(frame, last_cmd_);
  return Decide(frame.t);
}

std::optional<ControlOutput> OrbitController::Predict(
    double t, const std::optional<Telemetry>& telemetry) const {
  if (done_ || !has_last_t_) return std::nullopt;
  OrbitController c = *this;
  c.scene_ = scene_.Predicted(t, telemetry, last_cmd_);
  ControlOutput out = c.Decide(c.scene_.frame().t);
  out.capture.reset();  // the copy's capture decision waits for a perceived frame
  return out;
}

ControlOutput OrbitController::Decide(double t) {
  ControlOutput out;
  // Keep the target while its track lives; give up when lost too long.
  const Track* tr = target_ >= 0 ? scene_.Find(target_) : nullptr;
  if (target_ >= 0 &&
      (!tr || !tr->confirmed() || (!tr->updated() && t - tr->last_t > cfg_.lost_timeout_s))) {
    Release(false);
    tr = nullptr;
  }
  if (!tr && PickTarget(t)) tr = scene_.Find(target_);

  // Disturbance guard first: nothing else matters while animals flee.
  const double target_speed =
      tr && tr->updated() && tr->hits >= guard_cfg_.min_track_hits ? scene_.SpeedBL(*tr) : -1;
  const GuardVerdict g =
      guard_.Update(t, target_speed, scene_.GroupSpeeds(guard_cfg_.min_track_hits));
  if (tr) scene_.Describe(*tr, &out);
  if (g.active) {
    out.state = MissionState::kHold;
    out.cmd = g.cmd;
    out.note = "guard: " + g.reason;
    // Time spent holding does not count against the target's timeout.
    if (has_last_t_ && t > last_t_) target_start_t_ += t - last_t_;
  } else if (!tr) {
    Search(&out);
  } else if (!tr->updated()) {
    // Briefly lost (occluded): hold, looking where it should be.
    out.state = approaching_ ? MissionState::kApproach : MissionState::kOrient;
    out.cmd.yaw_rate = static_cast<float>(cfg_.yaw_gain * out.target_bearing_rad);
    out.note = "target lost: waiting";
  } else {
    if (goals_.Update(tr->id, t)) FlankDone(*tr, t);  // a burst ran out of time
    if (target_ < 0) {
      out.state = MissionState::kSearch;
      out.note = "flanks done: next animal";
    } else {
      Pursue(*tr, t, &out);
    }
  }
  out.cmd = LimitCommand(out.cmd, cfg_);
  last_cmd_ = out.cmd;
  last_t_ = t;
  has_last_t_ = true;
  return out;
}

}  // namespace doac
