#include "mission/herd_roster.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/error.h"
#include "core/geo.h"
#include "mission/tracked_scene.h"

namespace doac {
namespace {}  // namespace

RosterConfig RosterConfigFromConfig(const Json& config) {
  const Json& s = GetSection(GetSection(config, "mission", ""), "roster", "mission");
  const std::string w = "mission.roster";
  RosterConfig c;
  c.assoc_radius_m = GetNumber(s, "assoc_radius_m", c.assoc_radius_m, w);
  c.assoc_speed_mps = GetNumber(s, "assoc_speed_mps", c.assoc_speed_mps, w);
  c.max_assoc_gap_s = GetNumber(s, "max_assoc_gap_s", c.max_assoc_gap_s, w);
  c.size_tolerance = GetNumber(s, "size_tolerance", c.size_tolerance, w);
  c.cooldown_s = GetNumber(s, "cooldown_s", c.cooldown_s, w);
  c.position_smoothing = GetNumber(s, "position_smoothing", c.position_smoothing, w);
  c.heading_smoothing_s = GetNumber(s, "heading_smoothing_s", c.heading_smoothing_s, w);
  for (double v :
       {c.assoc_radius_m, c.assoc_speed_mps, c.max_assoc_gap_s, c.size_tolerance, c.cooldown_s}) {
    if (!(v >= 0) || !std::isfinite(v)) {
      throw Error(w + ": distances, speeds and times must be finite and not negative");
    }
  }
  if (!(c.position_smoothing > 0 && c.position_smoothing <= 1)) {
    throw Error(w + ".position_smoothing: must be in (0, 1]");
  }
  return c;
}

const char* RosterStateName(RosterState s) {
  switch (s) {
    case RosterState::kAvailable:
      return "available";
    case RosterState::kCoolingDown:
      return "cooling_down";
    case RosterState::kDone:
      return "done";
  }
  return "?";
}

HerdRoster::HerdRoster(const RosterConfig& cfg, const CameraConfig& camera,
                       const PositionErrors& errors)
    : cfg_(cfg), camera_(camera), errors_(errors) {}

void HerdRoster::ToLocal(double lat, double lon, double* n, double* e) const {
  GeoToLocal(origin_lat_, origin_lon_, lat, lon, n, e);
}

bool HerdRoster::DronePosition(const Telemetry& tel, double* north_m, double* east_m) const {
  if (!has_origin_ || !tel.has_gps) return false;
  ToLocal(tel.lat_deg, tel.lon_deg, north_m, east_m);
  return true;
}

bool HerdRoster::ToLatLon(double north_m, double east_m, double* lat_deg, double* lon_deg) const {
  if (!has_origin_) return false;
  LocalToGeo(origin_lat_, origin_lon_, north_m, east_m, lat_deg, lon_deg);
  return true;
}

RosterEntry* HerdRoster::Mutable(int id) {
  if (id < 1 || id > static_cast<int>(entries_.size())) return nullptr;
  return &entries_[id - 1];
}

const RosterEntry* HerdRoster::Find(int id) const {
  if (id < 1 || id > static_cast<int>(entries_.size())) return nullptr;
  return &entries_[id - 1];
}

int HerdRoster::IdOf(int track_id) const {
  const auto it = by_track_.find(track_id);
  return it == by_track_.end() ? -1 : it->second;
}

RosterEntry* HerdRoster::Reassociate(int cls, bool has_pos, double n, double e, double height,
                                     double t) {
  if (!has_pos) return nullptr;
  RosterEntry* best = nullptr;
  double best_d = 1e18;
  for (RosterEntry& r : entries_) {
    if (r.last_seen_t >= t || r.cls != cls || !r.has_position) continue;  // seen this frame
    const double gap = t - r.last_seen_t;
    if (gap > cfg_.max_assoc_gap_s) continue;
    if (height > 0 && r.height_m > 0 &&
        std::fabs(height - r.height_m) > cfg_.size_tolerance * std::max(height, r.height_m)) {
      continue;
    }
    const double d = std::hypot(n - r.north_m, e - r.east_m);
    if (d > cfg_.assoc_radius_m + cfg_.assoc_speed_mps * std::max(0.0, gap)) continue;
    if (d < best_d) {
      best_d = d;
      best = &r;
    }
  }
  return best;
}

void HerdRoster::Update(const TrackedScene& scene, double t) {
  const FrameInput& f = scene.frame();
  const std::optional<Telemetry>& tel = f.telemetry;
  // Tracks gone from the tracker leave their entries out of sight.
  for (RosterEntry& r : entries_) {
    if (r.track_id >= 0 && !scene.Find(r.track_id)) {
      r.track_id = -1;
      ++version_;
    }
    if (r.state == RosterState::kCoolingDown && t >= r.cooldown_until) {
      r.state = RosterState::kAvailable;
      ++version_;
    }
  }
  for (const Track& tr : scene.tracks()) {
    if (!tr.confirmed() || !tr.updated()) continue;
    // Where it stands, from this frame's box.
    std::optional<GroundFix> fix;
    if (tel) fix = LocateOnGround(tr.det.box, f.width, f.height, camera_, *tel, errors_);
    if (fix && !has_origin_) {
      has_origin_ = true;
      origin_lat_ = fix->lat_deg;
      origin_lon_ = fix->lon_deg;
    }
    double n = 0, e = 0;
    if (fix) ToLocal(fix->lat_deg, fix->lon_deg, &n, &e);
    const double range = scene.Range(tr);
    const double height =
        std::isfinite(range) && range > 0 ? tr.det.box.h() * range / scene.focal_px() : 0;

    RosterEntry* r = Mutable(IdOf(tr.id));
    if (!r) {
      r = Reassociate(tr.det.cls, fix.has_value(), n, e, height, t);
      if (!r) {
        RosterEntry fresh;
        fresh.id = static_cast<int>(entries_.size()) + 1;
        fresh.cls = tr.det.cls;
        fresh.first_seen_t = t;
        entries_.push_back(fresh);
        r = &entries_.back();
      }
      r->track_ids.push_back(tr.id);
      by_track_[tr.id] = r->id;
    }
    if (r->track_id != tr.id) fixes_[r->id].clear();  // a new track: its fixes start afresh
    r->track_id = tr.id;
    r->last_seen_t = t;
    if (height > 0) r->height_m = r->height_m > 0 ? 0.8 * r->height_m + 0.2 * height : height;
    if (fix) {
      const double a = r->has_position ? cfg_.position_smoothing : 1.0;
      r->north_m += a * (n - r->north_m);
      r->east_m += a * (e - r->east_m);
      LocalToGeo(origin_lat_, origin_lon_, r->north_m, r->east_m, &r->lat_deg, &r->lon_deg);
      r->uncertainty_m = fix->uncertainty_m;
      std::deque<Fix>& fx = fixes_[r->id];
      fx.push_back({t, n, e});
      while (!fx.empty() && fx.front().t < t - 1.0) fx.pop_front();
      if (fx.size() >= 8 && fx.back().t - fx.front().t >= 0.5) {
        double mt = 0, mn = 0, me = 0;
        for (const Fix& x : fx) mt += x.t, mn += x.n, me += x.e;
        mt /= fx.size(), mn /= fx.size(), me /= fx.size();
        double stt = 0, stn = 0, ste = 0;
        for (const Fix& x : fx) {
          stt += (x.t - mt) * (x.t - mt);
          stn += (x.t - mt) * (x.n - mn);
          ste += (x.t - mt) * (x.e - me);
        }
        r->ground_speed_mps = stt > 0 ? std::hypot(stn, ste) / stt : -1;
      } else {
        r->ground_speed_mps = -1;
      }
      r->has_position = true;
      r->position_t = t;
    }
    // Heading: the fused pose is the animal's heading relative to the line
    // of sight (front: facing the camera, left: its left flank toward it).
    const PoseFusion* pf = scene.Fusion(tr.id);
    if (tel && pf && pf->count() >= scene.pose_config().min_obs) {
      const Pose p = pf->best();
      if (pf->probs()[static_cast<int>(p)] >= 0.5) {
        const double los = tel->yaw_rad + scene.Bearing(tr);
        const double seen = WrapAngle(los + M_PI + static_cast<int>(p) * M_PI / 4);
        // Circular running mean (heading_smoothing_s): one pose class is
        // 45 degrees wide and a noisy frame flips to its neighbour.
        const double a =
            r->has_heading && cfg_.heading_smoothing_s > 0
                ? 1 - std::exp(-std::max(0.0, t - r->heading_t) / cfg_.heading_smoothing_s)
                : 1.0;
        r->heading_rad = WrapAngle(r->heading_rad + a * WrapAngle(seen - r->heading_rad));
        r->heading_t = t;
        r->has_heading = true;
      }
    }
    ++version_;
  }
}

void HerdRoster::Captured(int id, Pose flank, double quality, double t) {
  RosterEntry* r = Mutable(id);
  if (!r) return;
  FlankRecord& f = r->flanks[flank];
  if (f.frames == 0) f.first_t = t;
  ++f.frames;
  f.best_quality = std::max(f.best_quality, quality);
  ++version_;
}

void HerdRoster::CoolDown(int id, double t) {
  RosterEntry* r = Mutable(id);
  if (!r || r->state == RosterState::kDone) return;
  r->state = RosterState::kCoolingDown;
  r->cooldown_until = std::max(r->cooldown_until, t + cfg_.cooldown_s);
  ++version_;
}

void HerdRoster::MarkDone(int id) {
  RosterEntry* r = Mutable(id);
  if (!r || r->state == RosterState::kDone) return;
  r->state = RosterState::kDone;
  ++version_;
}

void HerdRoster::SetTarget(int id) {
  for (RosterEntry& r : entries_) {
    const bool want = r.id == id;
    if (r.target != want) {
      r.target = want;
      ++version_;
    }
  }
}

int HerdRoster::Insert(RosterEntry e) {
  e.id = static_cast<int>(entries_.size()) + 1;
  e.track_id = -1;
  entries_.push_back(e);
  ++version_;
  return e.id;
}

int HerdRoster::Resolve(int id) const {
  const RosterEntry* r = Find(id);
  for (int hops = 0; r && r->merged_into > 0 && hops <= static_cast<int>(entries_.size()); ++hops) {
    id = r->merged_into;
    r = Find(id);
  }
  return r ? id : -1;
}

int HerdRoster::individuals() const {
  int n = 0;
  for (const RosterEntry& r : entries_) n += r.merged_into == 0;
  return n;
}

bool HerdRoster::Merge(int from_id, int into_id) {
  RosterEntry* from = Mutable(Resolve(from_id));
  RosterEntry* into = Mutable(Resolve(into_id));
  if (!from || !into || from == into || from->cls != into->cls) return false;
  if (from->track_id >= 0 && into->track_id >= 0) return false;
  for (int tid : from->track_ids) {
    into->track_ids.push_back(tid);
    by_track_[tid] = into->id;
  }
  // The newer sighting is where the animal is now.
  if (from->track_id >= 0 || from->last_seen_t > into->last_seen_t) {
    into->track_id = from->track_id;
    into->last_seen_t = from->last_seen_t;
    if (from->height_m > 0) into->height_m = from->height_m;
    fixes_[into->id] = fixes_[from->id];
    into->ground_speed_mps = from->ground_speed_mps;
  }
  if (from->has_position && (!into->has_position || from->position_t >= into->position_t)) {
    into->has_position = true;
    into->north_m = from->north_m;
    into->east_m = from->east_m;
    into->lat_deg = from->lat_deg;
    into->lon_deg = from->lon_deg;
    into->uncertainty_m = from->uncertainty_m;
    into->position_t = from->position_t;
  }
  if (from->has_heading && (!into->has_heading || from->heading_t >= into->heading_t)) {
    into->has_heading = true;
    into->heading_rad = from->heading_rad;
    into->heading_t = from->heading_t;
  }
  into->first_seen_t = std::min(into->first_seen_t, from->first_seen_t);
  for (const auto& [pose, fr] : from->flanks) {
    FlankRecord& f = into->flanks[pose];
    f.first_t = f.frames == 0 ? fr.first_t : std::min(f.first_t, fr.first_t);
    f.frames += fr.frames;
    f.best_quality = std::max(f.best_quality, fr.best_quality);
  }
  if (from->state == RosterState::kCoolingDown && into->state != RosterState::kDone) {
    into->state = RosterState::kCoolingDown;
    into->cooldown_until = std::max(into->cooldown_until, from->cooldown_until);
  }
  into->target = into->target || from->target;
  from->merged_into = into->id;
  from->track_id = -1;
  from->has_position = false;
  from->state = RosterState::kDone;
  from->target = false;
  fixes_.erase(from->id);
  ++version_;
  return true;
}

Json HerdRoster::ToJson() const {
  Json list = Json::array();
  for (const RosterEntry& r : entries_) {
    Json flanks = Json::object();
    for (const auto& [pose, fr] : r.flanks) {
      flanks[PoseName(pose)] = {
          {"frames", fr.frames}, {"best_quality", fr.best_quality}, {"first_s", fr.first_t}};
    }
    Json j = {{"id", r.id},
              {"class", r.cls},
              {"track_ids", r.track_ids},
              {"state", RosterStateName(r.state)},
              {"flanks", flanks},
              {"first_seen_s", r.first_seen_t},
              {"last_seen_s", r.last_seen_t},
              {"in_sight", r.track_id >= 0},
              {"target", r.target}};
    if (r.merged_into > 0) j["merged_into"] = r.merged_into;
    j["position"] = r.has_position ? Json{{"north_m", r.north_m},
                                          {"east_m", r.east_m},
                                          {"lat_deg", r.lat_deg},
                                          {"lon_deg", r.lon_deg},
                                          {"uncertainty_m", r.uncertainty_m}}
                                   : Json();
    j["heading_deg"] =
        r.has_heading ? Json(std::fmod(r.heading_rad / kDeg + 360.0, 360.0)) : Json();
    if (r.state == RosterState::kCoolingDown) j["cooldown_until_s"] = r.cooldown_until;
    list.push_back(j);
  }
  Json out = {{"individuals", list}};
  out["origin"] = has_origin_ ? Json{{"lat_deg", origin_lat_}, {"lon_deg", origin_lon_}} : Json();
  return out;
}

}  // namespace doac
