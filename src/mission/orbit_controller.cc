#include "mission/orbit_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mission/orbit_direction.h"
#include "tracking/target_select.h"

namespace doac {

OrbitController::OrbitController(const Json& config)
    : cfg_(OrbitConfigFromConfig(config)),
      herd_cfg_(HerdConfigFromConfig(config)),
      roster_(RosterConfigFromConfig(config), CameraFromConfig(config),
              PositionErrorsFromConfig(config)),
      appearance_(AppearanceConfigFromConfig(config)),
      planner_(herd_cfg_),
      guard_cfg_(GuardConfigFromConfig(config)),
      scene_(config),
      goals_(FlankBurstConfigFromConfig(config)),
      guard_(guard_cfg_),
      dir_(cfg_.default_direction) {}

double OrbitController::GuardSpeed(const Track& t) const {
  const double image = scene_.SpeedBL(t);
  // With the herd rostered, an animal flees only when it also moves on the
  // ground: its own ground fixes do not move with the drone, so a fast
  // flight past a standing herd trips nothing.
  // A track too young for a ground speed is not judged yet (negative): its
  // image velocity is not settled either.
  const RosterEntry* r = herd_cfg_.enabled ? roster_.Find(roster_.IdOf(t.id)) : nullptr;
  if (!r || !r->has_position) return image;
  if (r->ground_speed_mps < 0) return -1;
  const double len = scene_.SpeciesOf(t).body_length_m;
  return len > 0 ? std::min(image, r->ground_speed_mps / len) : image;
}

GuardVerdict OrbitController::CheckGuard(double t, const Track* target) {
  const double speed =
      target && scene_.Judged(*target, guard_cfg_.min_track_hits) ? GuardSpeed(*target) : -1;
  std::vector<double> group;
  for (const Track& o : scene_.tracks()) {
    if (!scene_.Judged(o, guard_cfg_.min_track_hits)) continue;
    const double v = GuardSpeed(o);
    if (v >= 0) group.push_back(v);
  }
  GuardVerdict gv = guard_.Update(t, speed, group);
  return gv;
}

int OrbitController::Rid(const Track& t) const {
  const int id = roster_.IdOf(t.id);
  return id >= 0 ? id : -1000000 - t.id;  // not rostered: its own goals
}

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
  if (done && target_ >= 0) {
    scene_.MarkDone(target_);
    roster_.MarkDone(roster_.IdOf(target_));
  }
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
  return s.WithGoals(goals_.Goals(Rid(t), s));
}

bool OrbitController::Framed(const Box& b, double margin_scale) const {
  const FrameInput& f = scene_.frame();
  const double m = margin_scale * cfg_.edge_margin_frac * std::min(f.width, f.height);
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
  out->capture->individual = roster_.IdOf(t.id);
  goals_.Captured(Rid(t), out->capture->pose, time);
  roster_.Captured(out->capture->individual, out->capture->pose, 0, time);
  if (reason == "timeout_best_effort") goals_.Finish(Rid(t));
  if (!goals_.InBurst(Rid(t))) FlankDone(t, time);
  if (cfg_.max_captures > 0 && captures_ >= cfg_.max_captures) done_ = true;
}

void OrbitController::FlankDone(const Track& t, double time) {
  if (goals_.Complete(Rid(t), scene_.SpeciesOf(t))) {
    Release(true);
    return;
  }
  // On around the same animal to the missing flank, with a fresh timeout.
  target_start_t_ = time;
  approaching_ = false;
}

void OrbitController::Pursue(const Track& tr, double t, ControlOutput* out) {
  const SpeciesProfile aim = Aim(tr);
  std::string reason = goals_.Ready(Rid(tr), t) ? scene_.CaptureReason(tr, aim) : "";
  if (!reason.empty() && !Framed(tr.det.box)) reason.clear();
  const PoseFusion* f = scene_.Fusion(tr.id);
  const bool gate = f && SurfaceGate(*f, aim, scene_.pose_config(), approaching_);
  if (!reason.empty()) {
    CaptureFlank(tr, reason, t, out);
  } else if (goals_.InBurst(Rid(tr))) {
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
  roster_.Update(scene_, t);
  DronePose dp;
  if (HerdPose(&dp)) {
    HerdDecide(t, dp, &out);
  } else {
    OneAtATime(t, &out);
  }
  Opportunistic(t, &out);
  if (herd_cfg_.enabled) {  // the appearance check: captures first (the best views)
    std::vector<const CaptureDecision*> caps;
    if (out.capture) caps.push_back(&*out.capture);
    for (const CaptureDecision& c : out.also_captured) caps.push_back(&c);
    for (const CaptureDecision* c : caps) {
      appearance_.AskCaptured(roster_, c->individual, c->pose, c->box, scene_.frame().frame_idx, t,
                              &out.appearance);
    }
    appearance_.Ask(roster_, scene_, t, &out.appearance);
  }
  out.cmd = LimitCommand(out.cmd, cfg_);
  last_cmd_ = out.cmd;
  last_t_ = t;
  has_last_t_ = true;
  return out;
}

void OrbitController::OneAtATime(double t, ControlOutput* out) {
  // Keep the target while its track lives; give up when lost too long.
  const Track* tr = target_ >= 0 ? scene_.Find(target_) : nullptr;
  if (target_ >= 0 &&
      (!tr || !tr->confirmed() || (!tr->updated() && t - tr->last_t > cfg_.lost_timeout_s))) {
    Release(false);
    tr = nullptr;
  }
  if (!tr && PickTarget(t)) tr = scene_.Find(target_);

  // Disturbance guard first: nothing else matters while animals flee.
  const GuardVerdict g = CheckGuard(t, tr);
  if (tr) scene_.Describe(*tr, out);
  if (g.active) {
    out->state = MissionState::kHold;
    out->cmd = g.cmd;
    out->note = "guard: " + g.reason;
    // Time spent holding does not count against the target's timeout.
    if (has_last_t_ && t > last_t_) target_start_t_ += t - last_t_;
  } else if (!tr) {
    Search(out);
  } else if (!tr->updated()) {
    // Briefly lost (occluded): hold, looking where it should be.
    out->state = approaching_ ? MissionState::kApproach : MissionState::kOrient;
    out->cmd.yaw_rate = static_cast<float>(cfg_.yaw_gain * out->target_bearing_rad);
    out->note = "target lost: waiting";
  } else {
    if (goals_.Update(Rid(*tr), t)) FlankDone(*tr, t);  // a burst ran out of time
    if (target_ < 0) {
      out->state = MissionState::kSearch;
      out->note = "flanks done: next animal";
    } else {
      Pursue(*tr, t, out);
    }
  }
}

// --- Herd survey -----------------------------------------------------------

bool OrbitController::HerdPose(DronePose* dp) const {
  if (!herd_cfg_.enabled) return false;
  const auto& tel = scene_.frame().telemetry;
  if (!tel || !roster_.DronePosition(*tel, &dp->north_m, &dp->east_m)) return false;
  dp->alt_m = tel->alt_rel_m;
  dp->yaw_rad = tel->yaw_rad;
  return true;
}

const SpeciesProfile& OrbitController::SpeciesOfEntry(const RosterEntry& r) const {
  return scene_.SpeciesOfClass(r.cls);
}

std::vector<Pose> OrbitController::Needed(const RosterEntry& r, double t) const {
  const SpeciesProfile& s = SpeciesOfEntry(r);
  std::vector<Pose> out;
  const int rid = r.id;
  if (goals_.InBurst(rid)) return out;  // being collected right now
  for (Pose f : goals_.Goals(rid, s)) {
    const auto it = given_up_.find({rid, static_cast<int>(f)});
    if (it != given_up_.end() && t - it->second < 3 * herd_cfg_.dwell_s) continue;
    out.push_back(f);
  }
  return out;
}

double OrbitController::Overlap(const Track& t) const {
  const Box& b = t.det.box;
  if (b.area() <= 0) return 1;
  double covered = 0;
  for (const Track& o : scene_.tracks()) {
    if (o.id == t.id || !o.updated()) continue;
    covered = std::max(covered, static_cast<double>(IntersectionArea(b, o.det.box)) / b.area());
  }
  return covered;
}

void OrbitController::CollectedFlank(int rid, const Track& t) {
  if (goals_.InBurst(rid) || !goals_.Complete(rid, scene_.SpeciesOf(t))) return;
  roster_.MarkDone(rid);
  if (const RosterEntry* r = roster_.Find(rid)) {
    for (int id : r->track_ids) scene_.MarkDone(id);
  }
}

void OrbitController::Opportunistic(double t, ControlOutput* out) {
  const int taken = out->capture ? out->capture->track_id : -1;
  for (const Track& tr : scene_.tracks()) {
    if (tr.id == taken || !tr.confirmed() || !tr.updated()) continue;
    const int rid = roster_.IdOf(tr.id);
    if (rid < 0) continue;
    // The one-by-one profile's own target goes through Pursue.
    if (!plan_ && tr.id == target_) continue;
    const SpeciesProfile& s = scene_.SpeciesOf(tr);
    const std::vector<Pose> goals = goals_.Goals(rid, s);
    if (goals.empty() || !goals_.Ready(rid, t)) continue;
    const std::string reason = scene_.CaptureReason(tr, s.WithGoals(goals));
    if (reason.empty() || !Framed(tr.det.box, 2.0) || Overlap(tr) > herd_cfg_.max_overlap_frac)
      continue;
    CaptureDecision c = scene_.MakeCapture(tr, reason);
    c.individual = rid;
    c.target = plan_ && plan_->individual == rid;
    const CaptureCriteria& k = scene_.criteria();
    const double size = std::min(tr.det.box.w() / k.NeedW(), tr.det.box.h() / k.NeedH());
    goals_.Captured(rid, c.pose, t);
    roster_.Captured(rid, c.pose, std::min(1.0, size) * c.probs[static_cast<int>(c.pose)], t);
    CollectedFlank(rid, tr);
    ++captures_;
    if (c.target && !out->capture) {
      out->capture = c;
      out->state = MissionState::kCapture;
      out->note = "capture: " + reason;
    } else {
      out->also_captured.push_back(c);
    }
    if (cfg_.max_captures > 0 && captures_ >= cfg_.max_captures) done_ = true;
  }
}

void OrbitController::HerdDecide(double t, const DronePose& dp, ControlOutput* out) {
  // Bursts whose time is up collect their flank.
  for (const RosterEntry& r : roster_.entries()) {
    if (goals_.Update(r.id, t) && r.track_id >= 0) {
      if (const Track* tr = scene_.Find(r.track_id)) CollectedFlank(r.id, *tr);
    }
  }
  const RosterEntry* aim = plan_ ? roster_.Find(plan_->individual) : nullptr;
  const Track* tr = aim && aim->track_id >= 0 ? scene_.Find(aim->track_id) : nullptr;
  target_ = tr ? tr->id : -1;
  const GuardVerdict g = CheckGuard(t, tr);
  if (tr) scene_.Describe(*tr, out);
  if (g.active) {
    if (!guard_was_active_) {
      // Back off: everyone moving fast (and the target) rests a while.
      out->backoff = true;
      ++backoffs_;
      backoff_until_ = t + guard_cfg_.backoff_s;
      for (const Track& o : scene_.tracks()) {
        if (scene_.Judged(o, guard_cfg_.min_track_hits) && GuardSpeed(o) >= guard_cfg_.flee_bl_s) {
          roster_.CoolDown(roster_.IdOf(o.id), t);
        }
      }
      if (plan_) roster_.CoolDown(plan_->individual, t);
      plan_.reset();
      roster_.SetTarget(-1);
    }
    guard_was_active_ = true;
    out->state = MissionState::kHold;
    out->cmd = Command();
    // Up to the transit height, and away for backoff_s.
    if (dp.alt_m < herd_cfg_.transit_alt_m) {
      out->cmd.vertical = -static_cast<float>(herd_cfg_.vertical_speed_mps);
    }
    if (t < backoff_until_) out->cmd.forward = -static_cast<float>(guard_cfg_.backoff_mps);
    out->note = "back-off: " + g.reason;
    return;
  }
  guard_was_active_ = false;

  planner_.SetCamera(scene_.focal_px(), scene_.frame().height);
  planner_.SetCameraPitch(scene_.frame().telemetry ? scene_.frame().telemetry->gimbal_pitch_deg
                                                   : std::numeric_limits<double>::quiet_NaN());
  auto species = [this](const RosterEntry& r) -> const SpeciesProfile& {
    return SpeciesOfEntry(r);
  };
  auto needed = [this, t](const RosterEntry& r) { return Needed(r, t); };
  // The plan: kept while it stays good, re-scored every replan_s.
  if (plan_) {
    const std::vector<Pose> still = aim ? Needed(*aim, t) : std::vector<Pose>{};
    const bool wanted = std::find(still.begin(), still.end(), plan_->flank) != still.end();
    if (!wanted && !goals_.InBurst(plan_->individual)) plan_.reset();  // collected
  }
  // At the viewpoint: wait dwell_s for the flank, but only sight_s for an
  // animal that is not where the roster had it.
  if (plan_ && arrive_t_ >= 0 && tr && tr->updated()) target_seen_t_ = t;
  const bool unseen =
      plan_ && arrive_t_ >= 0 && t - std::max(arrive_t_, target_seen_t_) > herd_cfg_.sight_s;
  if (plan_ && arrive_t_ >= 0 && (t - arrive_t_ > herd_cfg_.dwell_s || unseen) &&
      !goals_.InBurst(plan_->individual)) {
    given_up_[{plan_->individual, static_cast<int>(plan_->flank)}] = t;
    plan_.reset();
  }
  if (!plan_) pouncing_ = false;
  if (!plan_ || t - plan_t_ >= herd_cfg_.replan_s) {
    // On the final run or at the viewpoint the plan's place is kept (the
    // animal turning a little is what waiting there is for); before that
    // it follows the animal's newest position and heading.
    const bool committed =
        plan_ && (herd_cfg_.pounce ? pouncing_ : arrive_t_ >= 0 || planner_.OnFinalRun(*plan_, dp));
    std::optional<HerdPlan> cur;
    if (plan_) {
      cur = committed ? planner_.Keep(*plan_, roster_, species, t)
                      : planner_.Rescore(*plan_, roster_, species, needed, dp, t);
    }
    // Watching, a plan whose heading estimate jumped (a pose misread) stays
    // while its place is still safe: the pose seen from there decides.
    if (herd_cfg_.pounce && plan_ && !cur) {
      cur = planner_.Keep(*plan_, roster_, species, t);
    }
    if (plan_ && !cur && goals_.InBurst(plan_->individual)) cur = plan_;
    std::optional<HerdPlan> best;
    if (!committed || !cur) best = planner_.Plan(roster_, species, needed, dp, t);
    // Near its watch point a plan is not traded for a slightly better one.
    const bool near_watch = herd_cfg_.pounce && plan_ && cur &&
                            std::hypot(cur->watch_n - dp.north_m, cur->watch_e - dp.east_m) <
                                herd_cfg_.descend_radius_m;
    if (near_watch && best && best->score() < 2 * herd_cfg_.switch_gain * cur->score())
      best.reset();
    if (!cur || (best && !committed && best->score() > herd_cfg_.switch_gain * cur->score())) {
      if (!cur || best->individual != cur->individual || best->flank != cur->flank) {
        arrive_t_ = -1;
        watch_t_ = -1;
        pouncing_ = false;
      }
      cur = best;
    }
    plan_ = cur;
    plan_t_ = t;
  }
  roster_.SetTarget(plan_ ? plan_->individual : -1);
  if (!plan_) {
    // Nothing to plan on yet (headings still being assessed) or every known
    // animal done or resting: watch the largest animal in view, else search.
    const Track* big = LargestTrack(scene_.tracks(), [&](const Track& o) {
      const RosterEntry* r = roster_.Find(roster_.IdOf(o.id));
      return o.updated() && r && r->state == RosterState::kAvailable;
    });
    // The nearest rostered animal not done, to look at from high up.
    const RosterEntry* near = nullptr;
    double near_d = 1e18;
    for (const RosterEntry& r : roster_.entries()) {
      if (r.state == RosterState::kDone || !r.has_position) continue;
      const double d = std::hypot(r.north_m - dp.north_m, r.east_m - dp.east_m);
      if (d < near_d) {
        near_d = d;
        near = &r;
      }
    }
    if (big) {
      out->state = MissionState::kOrient;
      out->cmd.yaw_rate = static_cast<float>(cfg_.yaw_gain * scene_.Bearing(*big));
      out->note = "assessing the herd";
    } else if (near) {
      // Back to where the herd was: from the transit height, far enough for
      // the camera to see it (the view's centre line meets the ground there).
      const double view =
          herd_cfg_.transit_alt_m /
          std::tan(std::max(0.2, -scene_.frame().telemetry->gimbal_pitch_deg * M_PI / 180));
      const double look = std::atan2(near->east_m - dp.east_m, near->north_m - dp.north_m);
      const double speed =
          std::clamp(0.3 * (near_d - view), -herd_cfg_.near_speed_mps, herd_cfg_.transit_speed_mps);
      const double turn = std::remainder(look - dp.yaw_rad, 2 * M_PI);
      out->state = MissionState::kSearch;
      out->cmd.forward = static_cast<float>(speed * std::cos(turn));
      out->cmd.lateral = static_cast<float>(speed * std::sin(turn));
      out->cmd.yaw_rate = static_cast<float>(cfg_.yaw_gain * turn);
      if (dp.alt_m < herd_cfg_.transit_alt_m) {
        out->cmd.vertical = -static_cast<float>(herd_cfg_.vertical_speed_mps);
      }
      out->note = "regroup: toward #" + std::to_string(near->id);
    } else {
      Search(out);
      if (dp.alt_m < herd_cfg_.transit_alt_m) {
        out->cmd.vertical = -static_cast<float>(herd_cfg_.vertical_speed_mps);
      }
    }
    return;
  }
  if (herd_cfg_.pounce) {
    PounceDecide(t, dp, tr, out);
    return;
  }
  out->cmd = planner_.Steer(*plan_, roster_, species, dp, cfg_.max_speed_mps);
  ShowViewpoint(out);
  const std::string what = PlanName();
  if (arrive_t_ < 0 && planner_.Arrived(*plan_, dp)) arrive_t_ = t;
  if (arrive_t_ >= 0) {
    out->state = MissionState::kApproach;
    // At the viewpoint: hold it, centred on the animal when in sight.
    if (tr && tr->updated()) HoldAtViewpoint(dp, *tr, out);
    out->note = "at viewpoint " + what;
    // The animal stands a pose off the wanted flank (its heading was a
    // class out, or it turned): circle round it to the flank, as the
    // one-by-one profile does, while that keeps clear of every FID.
    const PoseFusion* f = tr && tr->updated() ? scene_.Fusion(tr->id) : nullptr;
    if (f && f->count() >= scene_.pose_config().min_obs && !goals_.InBurst(plan_->individual)) {
      const int off = (static_cast<int>(f->best()) - static_cast<int>(plan_->flank) + 8) % 8;
      if (off != 0 && (herd_cfg_.round_any || off == 1 || off == 7) &&
          planner_.ClosestShare(roster_, species, dp.north_m, dp.east_m, dp.alt_m, t) >=
              herd_cfg_.min_fid_share) {
        Orient(*tr, scene_.Range(*tr), scene_.Bearing(*tr), out);
        out->state = MissionState::kApproach;
        if (out->cmd.vertical > 0 && dp.alt_m < plan_->alt_m - 0.5) out->cmd.vertical = 0;
        out->note = "at viewpoint " + what + ": round to the flank";
      }
    }
  } else {
    out->state = MissionState::kOrient;
    out->note = "to viewpoint " + what + " (sees " + std::to_string(plan_->also_sees) + " more)";
  }
}

void OrbitController::ShowViewpoint(ControlOutput* out) const {
  ControlOutput::Viewpoint vp;
  if (roster_.ToLatLon(plan_->north_m, plan_->east_m, &vp.lat_deg, &vp.lon_deg)) {
    vp.flank = plan_->flank;
    vp.individual = plan_->individual;
    out->viewpoint = vp;
  }
}

std::string OrbitController::PlanName() const {
  return "#" + std::to_string(plan_->individual) + " " + PoseName(plan_->flank);
}

void OrbitController::HoldAtViewpoint(const DronePose& dp, const Track& tr,
                                      ControlOutput* out) const {
  out->cmd.yaw_rate = static_cast<float>(cfg_.yaw_gain * scene_.Bearing(tr));
  FrameVertically(scene_.ControlBox(tr), scene_.Range(tr), out);
  // Framing never takes it below the viewpoint (closer to the herd).
  if (out->cmd.vertical > 0 && dp.alt_m < plan_->alt_m - 0.5) out->cmd.vertical = 0;
}

bool OrbitController::ShowsFlank(const Track* tr, Pose flank) const {
  const PoseFusion* f = tr && tr->updated() ? scene_.Fusion(tr->id) : nullptr;
  return f && f->count() >= scene_.pose_config().min_obs && f->best() == flank &&
         f->probs()[static_cast<int>(flank)] >= scene_.pose_config().gate;
}

void OrbitController::PounceDecide(double t, const DronePose& dp, const Track* tr,
                                   ControlOutput* out) {
  auto species = [this](const RosterEntry& r) -> const SpeciesProfile& {
    return SpeciesOfEntry(r);
  };
  // Any animal in view showing a flank it needs, with a safe viewpoint a
  // short run down its line of sight: go in on it now (what the camera
  // shows is fresher than the heading any plan was made on).
  if (!pouncing_ && !goals_.InBurst(plan_->individual) && herd_cfg_.max_run_m > 0) {
    std::optional<HerdPlan> now;
    const Track* now_tr = nullptr;
    for (const Track& o : scene_.tracks()) {
      if (!o.confirmed() || !o.updated()) continue;
      const RosterEntry* r = roster_.Find(roster_.IdOf(o.id));
      if (!r || r->state != RosterState::kAvailable || !r->has_position || !r->has_heading) {
        continue;
      }
      for (Pose f : Needed(*r, t)) {
        if (!ShowsFlank(&o, f)) continue;
        const double look = dp.yaw_rad + scene_.Bearing(o);
        std::optional<HerdPlan> p = planner_.SeenNow(*r, f, look, roster_, species, dp, t);
        if (p && (!now || p->score() > now->score())) {
          now = p;
          now_tr = &o;
        }
      }
    }
    if (now) {
      plan_ = now;
      plan_t_ = t;
      tr = now_tr;
      target_ = tr->id;
      roster_.SetTarget(plan_->individual);
      watch_t_ = t;  // called off, it climbs back to where it saw the flank
      pouncing_ = true;
      pounce_t_ = flank_seen_t_ = t;
    }
  }
  const std::string what = PlanName();
  if (!pouncing_) {
    if (watch_t_ < 0 && planner_.AtWatch(*plan_, dp)) watch_t_ = t;
    if (watch_t_ >= 0 && tr && tr->updated()) target_seen_t_ = t;
    const bool unseen = watch_t_ >= 0 && t - std::max(watch_t_, target_seen_t_) > herd_cfg_.sight_s;
    if (watch_t_ >= 0 && (t - watch_t_ > herd_cfg_.dwell_s || unseen)) {
      given_up_[{plan_->individual, static_cast<int>(plan_->flank)}] = t;
      plan_.reset();
      roster_.SetTarget(-1);
      out->state = MissionState::kOrient;
      out->note = "watched " + what + (unseen ? ": not in sight" : ": flank not shown");
      return;
    }
    if (watch_t_ >= 0 && ShowsFlank(tr, plan_->flank)) {
      pouncing_ = true;
      pounce_t_ = flank_seen_t_ = t;
    }
  } else {
    if (ShowsFlank(tr, plan_->flank) || goals_.InBurst(plan_->individual)) flank_seen_t_ = t;
    if (t - flank_seen_t_ > herd_cfg_.abort_s || t - pounce_t_ > herd_cfg_.dwell_s) {
      pouncing_ = false;  // the flank turned away: back up to the watch point
      watch_t_ = t;
    }
  }
  ShowViewpoint(out);
  out->cmd = planner_.Steer(*plan_, roster_, species, dp, cfg_.max_speed_mps, pouncing_);
  if (pouncing_) {
    out->state = MissionState::kApproach;
    out->note = "going in for " + what;
    if (planner_.Arrived(*plan_, dp) && tr && tr->updated()) HoldAtViewpoint(dp, *tr, out);
  } else {
    out->state = MissionState::kOrient;
    out->note = (watch_t_ >= 0 ? "watching " : "to watch point ") + what + " (sees " +
                std::to_string(plan_->also_sees) + " more)";
  }
}

void OrbitController::OnAppearance(const AppearanceVerdict& v) {
  const int from = roster_.Resolve(v.individual), into = roster_.Resolve(v.same_as);
  if (!herd_cfg_.enabled || !roster_.Merge(from, into)) return;
  goals_.Merge(from, into);
  if (plan_ && plan_->individual == from) plan_.reset();  // plan again, for `into`
}

}  // namespace doac
