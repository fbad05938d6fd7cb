#include "mission/flank_goals.h"

#include <algorithm>

#include "core/error.h"

namespace doac {

FlankBurstConfig FlankBurstConfigFromConfig(const Json& config) {
  const Json& s = GetSection(GetSection(config, "mission", ""), "orbit", "mission");
  const std::string w = "mission.orbit";
  FlankBurstConfig c;
  c.frames_per_flank = GetInt(s, "flank_frames", c.frames_per_flank, w);
  c.frame_interval_s = GetNumber(s, "flank_frame_interval_s", c.frame_interval_s, w);
  c.burst_s = GetNumber(s, "flank_burst_s", c.burst_s, w);
  if (c.frames_per_flank < 1) throw Error(w + ".flank_frames: must be at least 1");
  if (!(c.frame_interval_s >= 0)) throw Error(w + ".flank_frame_interval_s: must not be negative");
  if (!(c.burst_s >= 0)) throw Error(w + ".flank_burst_s: must not be negative");
  return c;
}

std::vector<Pose> FlankGoals::Goals(int id, const SpeciesProfile& s) const {
  const auto it = by_id_.find(id);
  const State* st = it == by_id_.end() ? nullptr : &it->second;
  if (st && st->in_burst) return {st->burst_flank};
  if (Complete(id, s)) return {};
  if (s.flanks.empty()) return s.surfaces;
  std::vector<Pose> out;
  for (Pose f : s.flanks) {
    if (!st || std::find(st->collected.begin(), st->collected.end(), f) == st->collected.end()) {
      out.push_back(f);
    }
  }
  return out;
}

bool FlankGoals::Complete(int id, const SpeciesProfile& s) const {
  const auto it = by_id_.find(id);
  if (it == by_id_.end()) return false;
  const State& st = it->second;
  if (st.in_burst) return false;
  if (s.flanks.empty()) return !st.collected.empty();
  for (Pose f : s.flanks) {
    if (std::find(st.collected.begin(), st.collected.end(), f) == st.collected.end()) return false;
  }
  return true;
}

bool FlankGoals::Ready(int id, double t) const {
  const auto it = by_id_.find(id);
  if (it == by_id_.end() || !it->second.in_burst) return true;
  return t - it->second.last_frame >= cfg_.frame_interval_s;
}

void FlankGoals::Close(State* s) {
  if (!s->in_burst) return;
  s->in_burst = false;
  if (std::find(s->collected.begin(), s->collected.end(), s->burst_flank) == s->collected.end()) {
    s->collected.push_back(s->burst_flank);
  }
}

void FlankGoals::Captured(int id, Pose flank, double t) {
  State& s = by_id_[id];
  if (s.in_burst && s.burst_flank != flank) Close(&s);
  if (!s.in_burst) {
    s.in_burst = true;
    s.burst_flank = flank;
    s.burst_start = t;
    s.burst_frames = 0;
  }
  s.last_frame = t;
  if (++s.burst_frames >= cfg_.frames_per_flank) Close(&s);
}

bool FlankGoals::Update(int id, double t) {
  const auto it = by_id_.find(id);
  if (it == by_id_.end() || !it->second.in_burst) return false;
  if (t - it->second.burst_start < cfg_.burst_s) return false;
  Close(&it->second);
  return true;
}

void FlankGoals::Finish(int id) {
  const auto it = by_id_.find(id);
  if (it != by_id_.end()) Close(&it->second);
}

bool FlankGoals::InBurst(int id) const {
  const auto it = by_id_.find(id);
  return it != by_id_.end() && it->second.in_burst;
}

std::vector<Pose> FlankGoals::Collected(int id) const {
  const auto it = by_id_.find(id);
  return it == by_id_.end() ? std::vector<Pose>{} : it->second.collected;
}

void FlankGoals::Merge(int from, int into) {
  const auto it = by_id_.find(from);
  if (it == by_id_.end() || from == into) return;
  const State f = it->second;
  by_id_.erase(it);
  State& s = by_id_[into];
  for (Pose p : f.collected) {
    if (std::find(s.collected.begin(), s.collected.end(), p) == s.collected.end()) {
      s.collected.push_back(p);
    }
  }
  if (f.in_burst && !s.in_burst) {
    s.in_burst = true;
    s.burst_flank = f.burst_flank;
    s.burst_start = f.burst_start;
    s.last_frame = f.last_frame;
    s.burst_frames = f.burst_frames;
  }
}

}  // namespace doac
