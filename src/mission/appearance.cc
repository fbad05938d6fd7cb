#include "mission/appearance.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "mission/herd_roster.h"
#include "mission/tracked_scene.h"

namespace doac {
namespace {

// The side a pose shows: left, right, or none (front and back views).
std::optional<Pose> SideOf(Pose p) {
  switch (p) {
    case Pose::kLeft:
    case Pose::kFrontLeft:
    case Pose::kBackLeft:
      return Pose::kLeft;
    case Pose::kRight:
    case Pose::kFrontRight:
    case Pose::kBackRight:
      return Pose::kRight;
    default:
      return std::nullopt;
  }
}

bool HasSide(const RosterEntry& r, Pose side) {
  for (const auto& [pose, fr] : r.flanks) {
    if (fr.frames > 0 && SideOf(pose) == side) return true;
  }
  return false;
}

}  // namespace

AppearanceConfig AppearanceConfigFromConfig(const Json& config) {
  const Json& s = GetSection(GetSection(config, "mission", ""), "appearance", "mission");
  const std::string w = "mission.appearance";
  AppearanceConfig c;
  c.enabled = GetBool(s, "enabled", c.enabled, w);
  c.min_box_px = GetNumber(s, "min_box_px", c.min_box_px, w);
  c.interval_s = GetNumber(s, "interval_s", c.interval_s, w);
  c.max_queries = GetInt(s, "max_queries", c.max_queries, w);
  c.max_references = GetInt(s, "max_references", c.max_references, w);
  c.max_pending = GetInt(s, "max_pending", c.max_pending, w);
  c.min_inliers = GetInt(s, "min_inliers", c.min_inliers, w);
  c.min_score = GetNumber(s, "min_score", c.min_score, w);
  if (!(c.min_box_px >= 0) || !(c.interval_s >= 0)) {
    throw Error(w + ": min_box_px and interval_s must not be negative");
  }
  if (c.max_queries < 0 || c.max_references < 1 || c.max_pending < 1 || c.min_inliers < 4) {
    throw Error(w + ": max_queries >= 0, max_references >= 1, max_pending >= 1, min_inliers >= 4");
  }
  if (!(c.min_score >= 0 && c.min_score <= 1)) throw Error(w + ".min_score: must be in [0, 1]");
  return c;
}

void AppearanceAsker::Ask(const HerdRoster& roster, const TrackedScene& scene, double t,
                          std::vector<AppearanceQuery>* out) {
  if (!cfg_.enabled || cfg_.max_queries == 0) return;
  for (const Track& tr : scene.tracks()) {
    if (!tr.confirmed() || !tr.updated()) continue;
    if (std::min(tr.det.box.w(), tr.det.box.h()) < cfg_.min_box_px) continue;
    const int id = roster.IdOf(tr.id);
    const RosterEntry* r = roster.Find(id);
    if (!r || r->merged_into > 0) continue;
    const PoseFusion* pf = scene.Fusion(tr.id);
    if (!pf || pf->count() < scene.pose_config().min_obs) continue;
    const Pose best = pf->best();
    if (pf->probs()[static_cast<int>(best)] < 0.5) continue;
    const std::optional<Pose> side = SideOf(best);
    if (!side) continue;
    Asked& a = asked_[{id, static_cast<int>(*side)}];
    if (a.count >= cfg_.max_queries || t - a.last_t < cfg_.interval_s) continue;
    AppearanceQuery q;
    for (const RosterEntry& o : roster.entries()) {
      if (o.id == id || o.merged_into > 0 || o.cls != r->cls || o.track_id >= 0) continue;
      if (HasSide(o, *side)) q.candidates.push_back(o.id);
    }
    if (q.candidates.empty()) continue;
    q.individual = id;
    q.track_id = tr.id;
    q.flank = *side;
    q.frame_idx = scene.frame().frame_idx;
    q.t = t;
    q.box = tr.det.box;
    out->push_back(std::move(q));
    ++a.count;
    a.last_t = t;
  }
}

}  // namespace doac
