#include "mission/herd_planner.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/error.h"

namespace doac {
namespace {

// The relative azimuth (heading minus line of sight) at which `flank` faces
// the camera: front is pi (facing it), left is pi + pi/2, ...
double FlankRel(Pose flank) { return M_PI + static_cast<int>(flank) * M_PI / 4; }

}  // namespace

HerdConfig HerdConfigFromConfig(const Json& config) {
  const Json& s = GetSection(GetSection(config, "mission", ""), "herd", "mission");
  const std::string w = "mission.herd";
  HerdConfig c;
  c.enabled = GetBool(s, "enabled", c.enabled, w);
  c.round_any = GetBool(s, "round_any", c.round_any, w);
  auto num = [&](const char* k, double* v) { *v = GetNumber(s, k, *v, w); };
  num("capture_range_m", &c.capture_range_m);
  num("max_fill", &c.max_fill);
  num("view_depression_deg", &c.view_depression_deg);
  c.view_follows_camera = GetBool(s, "view_follows_camera", c.view_follows_camera, w);
  num("view_below_axis_deg", &c.view_below_axis_deg);
  num("max_view_depression_deg", &c.max_view_depression_deg);
  num("transit_alt_m", &c.transit_alt_m);
  num("descend_radius_m", &c.descend_radius_m);
  num("arrive_radius_m", &c.arrive_radius_m);
  num("stage_m", &c.stage_m);
  num("transit_speed_mps", &c.transit_speed_mps);
  num("near_speed_mps", &c.near_speed_mps);
  num("slow_share", &c.slow_share);
  num("vertical_speed_mps", &c.vertical_speed_mps);
  num("settle_s", &c.settle_s);
  num("dwell_s", &c.dwell_s);
  num("sight_s", &c.sight_s);
  num("replan_s", &c.replan_s);
  num("keep_radius_m", &c.keep_radius_m);
  num("switch_gain", &c.switch_gain);
  num("altitude_weight", &c.altitude_weight);
  num("fid_margin", &c.fid_margin);
  num("min_fid_share", &c.min_fid_share);
  num("risk_weight_s", &c.risk_weight_s);
  num("flank_tolerance_deg", &c.flank_tolerance_deg);
  num("heading_age_s", &c.heading_age_s);
  num("position_age_s", &c.position_age_s);
  num("fov_deg", &c.fov_deg);
  num("view_offset_deg", &c.view_offset_deg);
  num("max_overlap_frac", &c.max_overlap_frac);
  c.pounce = GetBool(s, "pounce", c.pounce, w);
  num("watch_share", &c.watch_share);
  num("pounce_speed_mps", &c.pounce_speed_mps);
  num("abort_s", &c.abort_s);
  num("pair_bonus", &c.pair_bonus);
  num("max_run_m", &c.max_run_m);
  for (double v : {c.capture_range_m, c.transit_alt_m, c.transit_speed_mps, c.near_speed_mps,
                   c.vertical_speed_mps, c.heading_age_s, c.position_age_s, c.pounce_speed_mps}) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw Error(w + ": ranges, heights, speeds and ages must be positive and finite");
    }
  }
  if (!(c.view_depression_deg > 0 && c.view_depression_deg < 90)) {
    throw Error(w + ".view_depression_deg: must be between 0 and 90 degrees");
  }
  if (!(c.max_view_depression_deg > 0 && c.max_view_depression_deg < 90)) {
    throw Error(w + ".max_view_depression_deg: must be between 0 and 90 degrees");
  }
  if (!(std::fabs(c.view_below_axis_deg) < 45)) {
    throw Error(w + ".view_below_axis_deg: must be between -45 and 45 degrees");
  }
  if (!(c.max_overlap_frac >= 0 && c.max_overlap_frac <= 1)) {
    throw Error(w + ".max_overlap_frac: must be in [0, 1]");
  }
  return c;
}

double HerdPlanner::DisturbanceDistance(const RosterEntry& r, const SpeciesProfile& s, double n,
                                        double e, double alt) const {
  const double horiz = std::hypot(n - r.north_m, e - r.east_m);
  const double above = std::max(0.0, alt - s.body_height_m);
  return std::hypot(horiz, cfg_.altitude_weight * above);
}

double HerdPlanner::RiskAt(const HerdRoster& roster, const SpeciesOfEntry& species, double n,
                           double e, double alt) const {
  double risk = 0;
  for (const RosterEntry& r : roster.entries()) {
    if (!r.has_position) continue;
    const SpeciesProfile& s = species(r);
    const double fid = s.flight_initiation_m * cfg_.fid_margin;
    if (fid <= 0) continue;
    const double d = DisturbanceDistance(r, s, n, e, alt);
    if (d < fid) risk += (1 - d / fid) * (1 - d / fid);
  }
  return risk;
}

double HerdPlanner::ClosestShare(const HerdRoster& roster, const SpeciesOfEntry& species, double n,
                                 double e, double alt, double t) const {
  double share = 1e9;
  for (const RosterEntry& r : roster.entries()) {
    if (!r.has_position || (t >= 0 && t - r.position_t > cfg_.position_age_s)) continue;
    const SpeciesProfile& s = species(r);
    const double fid = s.flight_initiation_m * cfg_.fid_margin;
    if (fid <= 0) continue;
    share = std::min(share, DisturbanceDistance(r, s, n, e, alt) / fid);
  }
  return share;
}

double HerdPlanner::DepressionDeg() const {
  if (!cfg_.view_follows_camera || !std::isfinite(camera_pitch_deg_)) {
    return cfg_.view_depression_deg;
  }
  return std::clamp(-camera_pitch_deg_ + cfg_.view_below_axis_deg, 1.0,
                    cfg_.max_view_depression_deg);
}

HerdPlan HerdPlanner::Viewpoint(const RosterEntry& r, Pose flank, double offset_rad) const {
  HerdPlan p;
  p.individual = r.id;
  p.flank = flank;
  p.offset_rad = offset_rad;
  p.animal_n = r.north_m;
  p.animal_e = r.east_m;
  // Line of sight that shows `flank`: heading minus the flank's relative azimuth.
  p.look_rad = WrapAngle(r.heading_rad - FlankRel(flank) + offset_rad);
  const double dep = DepressionDeg() * kDeg;
  double range = cfg_.capture_range_m;
  if (focal_px_ > 0 && frame_h_ > 0 && r.height_m > 0) {
    range = std::max(range, focal_px_ * r.height_m / (cfg_.max_fill * frame_h_));
  }
  const double horiz = range * std::cos(dep);
  p.north_m = r.north_m - horiz * std::cos(p.look_rad);
  p.east_m = r.east_m - horiz * std::sin(p.look_rad);
  p.alt_m = range * std::sin(dep) + 0.5 * std::max(r.height_m, 1.0);
  return p;
}

std::optional<HerdPlan> HerdPlanner::Score(HerdPlan p, const HerdRoster& roster,
                                           const SpeciesOfEntry& species,
                                           const NeededFlanks& needed, const DronePose& drone,
                                           double t) const {
  const RosterEntry* a = roster.Find(p.individual);
  if (!a) return std::nullopt;
  if (ClosestShare(roster, species, p.north_m, p.east_m, p.alt_m, t) < cfg_.min_fid_share) {
    return std::nullopt;
  }
  const double tol = cfg_.flank_tolerance_deg * kDeg;
  // A flank whose mirror is already in hand completes an identifiable
  // pair: it counts 1 + pair_bonus.
  auto fresh = [&](const RosterEntry& r, Pose f) {
    return std::exp(-(t - r.heading_t) / cfg_.heading_age_s) *
           (r.HasFlank(MirrorPose(f)) ? 1 + cfg_.pair_bonus : 1.0);
  };
  p.gain = fresh(*a, p.flank);
  p.also_sees = 0;
  for (const RosterEntry& x : roster.entries()) {
    if (x.id == a->id || x.state != RosterState::kAvailable || !x.has_position || !x.has_heading ||
        t - x.position_t > cfg_.position_age_s) {
      continue;
    }
    const double dn = x.north_m - p.north_m, de = x.east_m - p.east_m;
    const double look = std::atan2(de, dn);
    if (std::fabs(WrapAngle(look - p.look_rad)) > 0.5 * cfg_.fov_deg * kDeg) continue;
    const double slant = std::hypot(std::hypot(dn, de), p.alt_m);
    if (slant < 0.7 * cfg_.capture_range_m || slant > 1.1 * cfg_.capture_range_m) continue;
    for (Pose f : needed(x)) {
      if (std::fabs(WrapAngle(x.heading_rad - look - FlankRel(f))) <= tol) {
        p.gain += fresh(x, f);
        ++p.also_sees;
      }
    }
  }
  // Flight time: up to transit height, across, down (or straight, when close).
  // With pounce the flight goes to the watch point; the run down the line
  // of sight and back is added.
  SetWatch(&p, roster, species, t);
  const double to_n = cfg_.pounce ? p.watch_n : p.north_m;
  const double to_e = cfg_.pounce ? p.watch_e : p.east_m;
  const double to_alt = cfg_.pounce ? p.watch_alt : p.alt_m;
  const double dist = std::hypot(to_n - drone.north_m, to_e - drone.east_m);
  double time = cfg_.settle_s;
  double risk = 0;
  if (cfg_.pounce) {
    const double run =
        std::hypot(std::hypot(p.watch_n - p.north_m, p.watch_e - p.east_m), p.watch_alt - p.alt_m);
    time += 2 * run / cfg_.pounce_speed_mps;
  }
  const double stage = cfg_.pounce ? 0.0 : cfg_.stage_m;
  if (cfg_.pounce && dist > cfg_.descend_radius_m &&
      ClearPath(roster, species, drone.north_m, drone.east_m, to_n, to_e,
                std::max(to_alt, drone.alt_m))) {
    time +=
        std::fabs(to_alt - drone.alt_m) / cfg_.vertical_speed_mps + dist / cfg_.transit_speed_mps;
  } else if (dist > cfg_.descend_radius_m) {
    const double high = std::max(cfg_.transit_alt_m, to_alt);
    time += std::fabs(high - drone.alt_m) / cfg_.vertical_speed_mps +
            (dist + stage) / cfg_.transit_speed_mps;
    // The path's risk, sampled every 3 m at transit height (seconds of exposure).
    const int steps = static_cast<int>(dist / 3.0) + 1;
    for (int i = 1; i <= steps; ++i) {
      const double f = static_cast<double>(i) / steps;
      risk += RiskAt(roster, species, drone.north_m + f * (to_n - drone.north_m),
                     drone.east_m + f * (to_e - drone.east_m), high) *
              (dist / steps) / cfg_.transit_speed_mps;
    }
  } else {
    time += std::fabs(to_alt - drone.alt_m) / cfg_.vertical_speed_mps + dist / cfg_.near_speed_mps;
  }
  // Exposure at the viewpoint: the whole dwell, or with pounce only the
  // burst there (flank_burst_s is the controller's; a few seconds).
  risk +=
      RiskAt(roster, species, p.north_m, p.east_m, p.alt_m) * (cfg_.pounce ? 4.0 : cfg_.dwell_s);
  p.risk = risk;
  p.cost_s = time + cfg_.risk_weight_s * risk;
  return p;
}

std::optional<HerdPlan> HerdPlanner::Plan(const HerdRoster& roster, const SpeciesOfEntry& species,
                                          const NeededFlanks& needed, const DronePose& drone,
                                          double t) const {
  std::optional<HerdPlan> best;
  for (const RosterEntry& r : roster.entries()) {
    if (r.state != RosterState::kAvailable || !r.has_position || !r.has_heading ||
        t - r.position_t > cfg_.position_age_s) {
      continue;
    }
    for (Pose f : needed(r)) {
      for (double off : {0.0, -cfg_.view_offset_deg, cfg_.view_offset_deg}) {
        std::optional<HerdPlan> p =
            Score(Viewpoint(r, f, off * kDeg), roster, species, needed, drone, t);
        if (p && (!best || p->score() > best->score())) best = p;
      }
    }
  }
  return best;
}

std::optional<HerdPlan> HerdPlanner::Rescore(const HerdPlan& plan, const HerdRoster& roster,
                                             const SpeciesOfEntry& species,
                                             const NeededFlanks& needed, const DronePose& drone,
                                             double t) const {
  const RosterEntry* r = roster.Find(plan.individual);
  if (!r || r->state != RosterState::kAvailable || !r->has_position || !r->has_heading) {
    return std::nullopt;
  }
  const std::vector<Pose> want = needed(*r);
  if (std::find(want.begin(), want.end(), plan.flank) == want.end()) return std::nullopt;
  std::optional<HerdPlan> p =
      Score(Viewpoint(*r, plan.flank, plan.offset_rad), roster, species, needed, drone, t);
  if (p || !cfg_.pounce) return p;
  // The animal turned and its viewpoint came too close to another: the
  // other offsets of the same flank, before the plan is given up.
  for (double off : {0.0, -cfg_.view_offset_deg, cfg_.view_offset_deg}) {
    std::optional<HerdPlan> q =
        Score(Viewpoint(*r, plan.flank, off * kDeg), roster, species, needed, drone, t);
    if (q && (!p || q->score() > p->score())) p = q;
  }
  return p;
}

std::optional<HerdPlan> HerdPlanner::Keep(const HerdPlan& plan, const HerdRoster& roster,
                                          const SpeciesOfEntry& species, double t) const {
  const RosterEntry* r = roster.Find(plan.individual);
  if (!r || r->state != RosterState::kAvailable || !r->has_position) return std::nullopt;
  if (std::hypot(r->north_m - plan.animal_n, r->east_m - plan.animal_e) > cfg_.keep_radius_m) {
    return std::nullopt;
  }
  if (ClosestShare(roster, species, plan.north_m, plan.east_m, plan.alt_m, t) <
      cfg_.min_fid_share) {
    return std::nullopt;
  }
  return plan;
}

double HerdPlanner::Behind(const HerdPlan& plan, const DronePose& drone) const {
  const double rn = drone.north_m - plan.north_m, re = drone.east_m - plan.east_m;
  return -(rn * std::cos(plan.look_rad) + re * std::sin(plan.look_rad));
}

bool HerdPlanner::OnFinalRun(const HerdPlan& plan, const DronePose& drone) const {
  const double un = std::cos(plan.look_rad), ue = std::sin(plan.look_rad);
  const double rn = drone.north_m - plan.north_m, re = drone.east_m - plan.east_m;
  const double behind = Behind(plan, drone);
  const double side = std::fabs(-rn * ue + re * un);
  return behind > -cfg_.arrive_radius_m && behind < cfg_.stage_m + 5 &&
         side < std::max(3.0, 0.3 * behind);
}

std::optional<HerdPlan> HerdPlanner::SeenNow(const RosterEntry& r, Pose flank, double look_rad,
                                             const HerdRoster& roster,
                                             const SpeciesOfEntry& species, const DronePose& drone,
                                             double t) const {
  const double offset = WrapAngle(look_rad - WrapAngle(r.heading_rad - FlankRel(flank)));
  HerdPlan p = Viewpoint(r, flank, offset);
  const double run = std::hypot(std::hypot(p.north_m - drone.north_m, p.east_m - drone.east_m),
                                p.alt_m - drone.alt_m);
  if (run > cfg_.max_run_m) return std::nullopt;
  if (ClosestShare(roster, species, p.north_m, p.east_m, p.alt_m, t) < cfg_.min_fid_share) {
    return std::nullopt;
  }
  p.watch_n = drone.north_m;
  p.watch_e = drone.east_m;
  p.watch_alt = drone.alt_m;
  p.gain = r.HasFlank(MirrorPose(flank)) ? 1 + cfg_.pair_bonus : 1.0;
  p.cost_s = cfg_.settle_s + 2 * run / cfg_.pounce_speed_mps;
  return p;
}

void HerdPlanner::SetWatch(HerdPlan* p, const HerdRoster& roster, const SpeciesOfEntry& species,
                           double t) const {
  const double dep = DepressionDeg() * kDeg;
  const double top = std::max(cfg_.transit_alt_m, p->alt_m);
  const double un = std::cos(p->look_rad), ue = std::sin(p->look_rad);
  const double longest = (top - p->alt_m) / std::sin(dep);
  for (double u = 0;; u += 0.5) {
    const double s = std::min(u, longest);
    const double n = p->north_m - s * std::cos(dep) * un, e = p->east_m - s * std::cos(dep) * ue;
    const double alt = p->alt_m + s * std::sin(dep);
    if (s >= longest || ClosestShare(roster, species, n, e, alt, t) >= cfg_.watch_share) {
      p->watch_n = n;
      p->watch_e = e;
      p->watch_alt = alt;
      return;
    }
  }
}

bool HerdPlanner::ClearPath(const HerdRoster& roster, const SpeciesOfEntry& species, double n0,
                            double e0, double n1, double e1, double alt) const {
  const double len = std::hypot(n1 - n0, e1 - e0);
  const int steps = static_cast<int>(len / 2.0) + 1;
  for (int i = 0; i <= steps; ++i) {
    const double f = static_cast<double>(i) / steps;
    if (ClosestShare(roster, species, n0 + f * (n1 - n0), e0 + f * (e1 - e0), alt) <
        cfg_.watch_share) {
      return false;
    }
  }
  return true;
}

bool HerdPlanner::Within(double n, double e, double alt, const DronePose& drone) const {
  return std::hypot(n - drone.north_m, e - drone.east_m) <= cfg_.arrive_radius_m &&
         std::fabs(alt - drone.alt_m) <= 1.5;
}

bool HerdPlanner::AtWatch(const HerdPlan& plan, const DronePose& drone) const {
  return Within(plan.watch_n, plan.watch_e, plan.watch_alt, drone);
}

bool HerdPlanner::EntersFid(const HerdRoster& roster, const SpeciesOfEntry& species,
                            const DronePose& drone, double vn, double ve) const {
  const double ahead = 2.0;  // s
  const double share = ClosestShare(roster, species, drone.north_m, drone.east_m, drone.alt_m);
  const double share2 =
      ClosestShare(roster, species, drone.north_m + vn * ahead, drone.east_m + ve * ahead,
                   drone.alt_m + cfg_.vertical_speed_mps * ahead);
  return share2 < 1.0 && share2 < share;
}

Command HerdPlanner::ToBody(const HerdPlan& plan, const HerdRoster& roster, const DronePose& drone,
                            double vn, double ve, double up, double max_speed_mps) const {
  const double vh = std::hypot(vn, ve);
  if (vh > max_speed_mps) {
    vn *= max_speed_mps / vh;
    ve *= max_speed_mps / vh;
  }
  Command c;
  const double cy = std::cos(drone.yaw_rad), sy = std::sin(drone.yaw_rad);
  c.forward = static_cast<float>(vn * cy + ve * sy);
  c.lateral = static_cast<float>(-vn * sy + ve * cy);
  c.vertical = static_cast<float>(-up);  // +down
  const RosterEntry* a = roster.Find(plan.individual);
  const double look =
      a ? std::atan2(a->east_m - drone.east_m, a->north_m - drone.north_m) : plan.look_rad;
  c.yaw_rate = static_cast<float>(1.2 * WrapAngle(look - drone.yaw_rad));
  return c;
}

void HerdPlanner::PushOut(const HerdRoster& roster, const SpeciesOfEntry& species,
                          const DronePose& drone, int except, double* vn, double* ve,
                          double* want_alt) const {
  for (const RosterEntry& r : roster.entries()) {
    if (!r.has_position || r.id == except) continue;
    const SpeciesProfile& s = species(r);
    const double fid = s.flight_initiation_m * cfg_.fid_margin;
    const double d = DisturbanceDistance(r, s, drone.north_m, drone.east_m, drone.alt_m);
    if (fid <= 0 || d >= fid * cfg_.min_fid_share) continue;
    const double an = drone.north_m - r.north_m, ae = drone.east_m - r.east_m;
    const double h = std::max(std::hypot(an, ae), 0.1);
    const double push = cfg_.near_speed_mps * (1 - d / (fid * cfg_.min_fid_share)) * 2;
    *vn += push * an / h;
    *ve += push * ae / h;
    *want_alt = std::max(*want_alt, drone.alt_m + 2);
  }
}

Command HerdPlanner::SteerPounce(const HerdPlan& plan, const HerdRoster& roster,
                                 const SpeciesOfEntry& species, const DronePose& drone,
                                 double max_speed_mps, bool go_in) const {
  const double dep = DepressionDeg() * kDeg;
  const double un = std::cos(plan.look_rad), ue = std::sin(plan.look_rad);
  const double behind = Behind(plan, drone);  // metres short of the viewpoint on the line
  const double rn = drone.north_m - plan.north_m, re = drone.east_m - plan.east_m;
  const double side = std::fabs(-rn * ue + re * un);
  const double line_len = std::hypot(plan.watch_n - plan.north_m, plan.watch_e - plan.east_m);
  const bool on_line =
      behind > -cfg_.arrive_radius_m && behind < line_len + 3 && side < std::max(2.0, 0.2 * behind);
  // Height of the line of sight `b` metres short of the viewpoint.
  auto line_alt = [&](double b) {
    return plan.alt_m + std::clamp(b, 0.0, line_len) * std::tan(dep);
  };
  double gn, ge, want_alt, speed;
  const bool down = go_in && on_line;
  if (down) {
    gn = plan.north_m;
    ge = plan.east_m;
    want_alt = line_alt(behind);
    speed = std::min(cfg_.pounce_speed_mps, 0.8 * std::max(0.0, behind) + 0.3);
  } else {
    gn = plan.watch_n;
    ge = plan.watch_e;
    const double dist = std::hypot(gn - drone.north_m, ge - drone.east_m);
    if (on_line) {
      want_alt = line_alt(behind);  // back up the line after a pounce
      speed = std::min(cfg_.pounce_speed_mps, 0.8 * dist + 0.2);
    } else {
      // Straight across at the watch height when that keeps outside every
      // FID (no climb and descent), else high; down to the watch height
      // over the last descend_radius_m (continuously: no step in the
      // command as the drone crosses a radius).
      const double high = std::max(cfg_.transit_alt_m, plan.watch_alt);
      const double cruise = ClearPath(roster, species, drone.north_m, drone.east_m, gn, ge,
                                      std::max(plan.watch_alt, drone.alt_m))
                                ? std::clamp(drone.alt_m, plan.watch_alt, high)
                                : high;
      const double f = cfg_.descend_radius_m > 0
                           ? std::clamp(dist / cfg_.descend_radius_m - 1.0, 0.0, 1.0)
                           : 1.0;
      want_alt = plan.watch_alt + f * (cruise - plan.watch_alt);
      speed = std::min(cfg_.transit_speed_mps, 0.6 * dist + 0.2);
    }
  }
  speed = std::min(speed, max_speed_mps);
  const double dn = gn - drone.north_m, de = ge - drone.east_m;
  const double dist = std::hypot(dn, de);
  double vn = dist > 1e-6 ? speed * dn / dist : 0, ve = dist > 1e-6 ? speed * de / dist : 0;
  // Off the line and low: climb before entering anyone's FID.
  if (!on_line && drone.alt_m < want_alt - 1 && EntersFid(roster, species, drone, vn, ve)) {
    vn = ve = 0;
  }
  // Going in, the target's own FID share is the viewpoint's (checked when
  // planned); every other animal still pushes the drone out.
  PushOut(roster, species, drone, down ? plan.individual : -1, &vn, &ve, &want_alt);
  const double vmax = down || on_line
                          ? std::max(cfg_.vertical_speed_mps, cfg_.pounce_speed_mps * std::sin(dep))
                          : cfg_.vertical_speed_mps;
  const double up = std::clamp(1.0 * (want_alt - drone.alt_m), -vmax, vmax);
  return ToBody(plan, roster, drone, vn, ve, up, max_speed_mps);
}

bool HerdPlanner::Arrived(const HerdPlan& plan, const DronePose& drone) const {
  return Within(plan.north_m, plan.east_m, plan.alt_m, drone);
}

Command HerdPlanner::Steer(const HerdPlan& plan, const HerdRoster& roster,
                           const SpeciesOfEntry& species, const DronePose& drone,
                           double max_speed_mps, bool go_in) const {
  if (cfg_.pounce) return SteerPounce(plan, roster, species, drone, max_speed_mps, go_in);
  // The last stage_m run to the viewpoint is flown along the line of sight,
  // descending from the transit height, so the camera sees what the drone
  // comes down to; anywhere else it first flies high to the start of it.
  const double un = std::cos(plan.look_rad), ue = std::sin(plan.look_rad);
  const double behind = Behind(plan, drone);  // metres short of the viewpoint on the line
  const bool on_line = OnFinalRun(plan, drone);
  const double high = std::max(cfg_.transit_alt_m, plan.alt_m);
  double gn = plan.north_m, ge = plan.east_m, want_alt = high;
  if (on_line) {
    want_alt = plan.alt_m + (high - plan.alt_m) * std::clamp(behind / cfg_.stage_m, 0.0, 1.0);
  } else {
    gn -= cfg_.stage_m * un;
    ge -= cfg_.stage_m * ue;
  }
  const double dn = gn - drone.north_m, de = ge - drone.east_m;
  const double dist = std::hypot(dn, de);
  const double share = ClosestShare(roster, species, drone.north_m, drone.east_m, drone.alt_m);
  double speed =
      std::min({cfg_.transit_speed_mps, 0.6 * dist + (on_line ? 0 : 0.5), max_speed_mps});
  if (share < cfg_.slow_share) speed = std::min(speed, cfg_.near_speed_mps);
  double vn = dist > 1e-6 ? speed * dn / dist : 0, ve = dist > 1e-6 ? speed * de / dist : 0;
  // Still low on the way: climb before entering anyone's FID.
  if (!on_line && drone.alt_m < want_alt - 1 && EntersFid(roster, species, drone, vn, ve)) {
    vn = ve = 0;
  }
  // Inside an animal's FID: away from it and up, never down.
  PushOut(roster, species, drone, -1, &vn, &ve, &want_alt);
  // Never down while inside the share of a FID a viewpoint may have.
  if (share < cfg_.min_fid_share) want_alt = std::max(want_alt, drone.alt_m);
  const double up =
      std::clamp(0.8 * (want_alt - drone.alt_m), -cfg_.vertical_speed_mps, cfg_.vertical_speed_mps);
  return ToBody(plan, roster, drone, vn, ve, up, max_speed_mps);
}

}  // namespace doac
