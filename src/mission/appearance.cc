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
  c.from_captures = GetBool(s, "from_captures", c.from_captures, w);
  c.from_tracks = GetBool(s, "from_tracks", c.from_tracks, w);
  if (!(c.min_box_px >= 0) || !(c.interval_s >= 0)) {
    throw Error(w + ": min_box_px and interval_s must not be negative");
  }
  if (c.max_queries < 0 || c.max_references < 1 || c.max_pending < 1 || c.min_inliers < 4) {
    throw Error(w + ": max_queries >= 0, max_references >= 1, max_pending >= 1, min_inliers >= 4");
  }
  if (!(c.min_score >= 0 && c.min_score <= 1)) throw Error(w + ".min_score: must be in [0, 1]");
  return c;
}

bool AppearanceAsker::Question(const HerdRoster& roster, int id, Pose side, int track_id,
                               const Box& box, int64_t frame_idx, double t,
                               std::vector<AppearanceQuery>* out) {
  const RosterEntry* r = roster.Find(id);
  if (!r || r->merged_into > 0) return false;
  Asked& a = asked_[{id, static_cast<int>(side)}];
  if (a.count >= cfg_.max_queries || t - a.last_t < cfg_.interval_s) return false;
  AppearanceQuery q;
  for (const RosterEntry& o : roster.entries()) {
    // Candidates: every entry that is another individual of the class, out
    // of sight now (entries merged into one count as it).
    const RosterEntry* root = roster.Find(roster.Resolve(o.id));
    if (!root || root->id == id || root->cls != r->cls || root->track_id >= 0) continue;
    if (HasSide(o, side)) q.candidates.push_back(o.id);
  }
  if (q.candidates.empty()) return false;
  q.individual = id;
  q.track_id = track_id;
  q.flank = side;
  q.frame_idx = frame_idx;
  q.t = t;
  q.box = box;
  out->push_back(std::move(q));
  ++a.count;
  a.last_t = t;
  return true;
}

void AppearanceAsker::Ask(const HerdRoster& roster, const TrackedScene& scene, double t,
                          std::vector<AppearanceQuery>* out) {
  if (!cfg_.enabled || !cfg_.from_tracks || cfg_.max_queries == 0) return;
  for (const Track& tr : scene.tracks()) {
    if (!tr.confirmed() || !tr.updated()) continue;
    if (std::min(tr.det.box.w(), tr.det.box.h()) < cfg_.min_box_px) continue;
    const int id = roster.IdOf(tr.id);
    const PoseFusion* pf = scene.Fusion(tr.id);
    if (id < 0 || !pf || pf->count() < scene.pose_config().min_obs) continue;
    const Pose best = pf->best();
    if (pf->probs()[static_cast<int>(best)] < 0.5) continue;
    const std::optional<Pose> side = SideOf(best);
    if (!side) continue;
    Question(roster, id, *side, tr.id, tr.det.box, scene.frame().frame_idx, t, out);
  }
}

void AppearanceAsker::AskCaptured(const HerdRoster& roster, int individual, Pose flank,
                                  const Box& box, int64_t frame_idx, double t,
                                  std::vector<AppearanceQuery>* out) {
  if (!cfg_.enabled || !cfg_.from_captures || cfg_.max_queries == 0) return;
  const std::optional<Pose> side = SideOf(flank);
  if (!side) return;
  const RosterEntry* r = roster.Find(individual);
  Question(roster, individual, *side, r ? r->track_id : -1, box, frame_idx, t, out);
}

}  // namespace doac
