#include "tracking/byte_tracker.h"

#include <algorithm>

#include "core/error.h"
#include "tracking/assignment.h"

namespace doac {

TrackerConfig TrackerConfigFromConfig(const Json& config) {
  const Json& m = GetSection(config, "mission", "");
  const Json& s = GetSection(m, "tracker", "mission");
  const std::string w = "mission.tracker";
  TrackerConfig c;
  c.high_conf = static_cast<float>(GetNumber(s, "high_conf", c.high_conf, w));
  c.low_conf = static_cast<float>(GetNumber(s, "low_conf", c.low_conf, w));
  c.new_track_conf = static_cast<float>(GetNumber(s, "new_track_conf", c.new_track_conf, w));
  c.match_iou = static_cast<float>(GetNumber(s, "match_iou", c.match_iou, w));
  c.low_match_iou = static_cast<float>(GetNumber(s, "low_match_iou", c.low_match_iou, w));
  c.tentative_iou = static_cast<float>(GetNumber(s, "tentative_iou", c.tentative_iou, w));
  c.min_hits = GetInt(s, "min_hits", c.min_hits, w);
  c.max_age = GetInt(s, "max_age", c.max_age, w);
  c.default_dt = GetNumber(s, "default_dt", c.default_dt, w);
  if (!(c.low_conf <= c.high_conf)) throw Error(w + ".low_conf: must not exceed high_conf");
  for (float v : {c.match_iou, c.low_match_iou, c.tentative_iou}) {
    if (!(v > 0 && v <= 1)) throw Error(w + ": IoU thresholds must be in (0, 1]");
  }
  if (c.min_hits < 1) throw Error(w + ".min_hits: must be at least 1");
  if (c.max_age < 0) throw Error(w + ".max_age: must not be negative");
  if (!(c.default_dt > 0)) throw Error(w + ".default_dt: must be positive");
  return c;
}

const Track* ByteTracker::Find(int id) const {
  for (const Track& t : tracks_) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

void ByteTracker::Reset() {
  tracks_.clear();
  has_t_ = false;
}

ByteTracker ByteTracker::Predicted(double t, const CameraMotion& camera) const {
  ByteTracker out = *this;
  if (!has_t_ || !(t > last_t_)) return out;
  const double dt = t - last_t_;
  for (Track& tr : out.tracks_) {
    const Box before = tr.filter.box();
    if (camera) {
      const auto [dx, dy] = camera(tr, dt);
      tr.filter.Shift(dx, dy);
    }
    tr.filter.Predict(dt);
    const Box after = tr.filter.box();
    const Box& d = tr.det.box;
    const float sx = before.w() > 0 ? after.w() / before.w() : 1.f;
    const float sy = before.h() > 0 ? after.h() / before.h() : 1.f;
    const float cx = d.cx() + (after.cx() - before.cx());
    const float cy = d.cy() + (after.cy() - before.cy());
    const float hw = 0.5f * d.w() * sx, hh = 0.5f * d.h() * sy;
    tr.det.box = Box{cx - hw, cy - hh, cx + hw, cy + hh};
  }
  out.last_t_ = t;
  return out;
}

std::vector<Detection> ByteTracker::Update(const std::vector<Detection>& dets, double t,
                                           const CameraMotion& camera) {
  double dt = cfg_.default_dt;
  if (has_t_ && t > last_t_) dt = t - last_t_;
  if (!has_t_ || t > last_t_) last_t_ = t;
  has_t_ = true;
  for (Track& tr : tracks_) {
    if (camera) {
      const auto [dx, dy] = camera(tr, dt);
      tr.filter.Shift(dx, dy);
    }
    tr.filter.Predict(dt);
  }

  std::vector<Detection> out = dets;
  for (Detection& d : out) d.track_id = -1;
  std::vector<int> high, low;
  for (int i = 0; i < static_cast<int>(dets.size()); ++i) {
    if (dets[i].conf >= cfg_.high_conf) {
      high.push_back(i);
    } else if (dets[i].conf >= cfg_.low_conf) {
      low.push_back(i);
    }
  }
  std::vector<bool> matched(tracks_.size(), false);
  auto assign = [&](int ti, int di) {
    Track& tr = tracks_[ti];
    matched[ti] = true;
    tr.filter.Update(dets[di].box);
    tr.det = dets[di];
    ++tr.hits;
    tr.misses = 0;
    tr.last_t = t;
    if (tr.state == TrackState::kLost ||
        (tr.state == TrackState::kTentative && tr.hits >= cfg_.min_hits)) {
      tr.state = TrackState::kTracked;
    }
    tr.det.track_id = tr.id;
    if (tr.confirmed()) out[di].track_id = tr.id;
  };
  // Runs one association stage between the tracks in `pool` and the
  // detections in `cand`; removes matched detections from `cand`.
  auto stage = [&](const std::vector<int>& pool, std::vector<int>* cand, float min_iou) {
    std::vector<Box> tb, db;
    for (int ti : pool) tb.push_back(tracks_[ti].box());
    for (int di : *cand) db.push_back(dets[di].box);
    std::vector<bool> used(cand->size(), false);
    for (const auto& [r, c] : GreedyIoUMatch(tb, db, min_iou)) {
      assign(pool[r], (*cand)[c]);
      used[c] = true;
    }
    std::vector<int> rest;
    for (size_t k = 0; k < cand->size(); ++k) {
      if (!used[k]) rest.push_back((*cand)[k]);
    }
    *cand = rest;
  };
  auto pool_of = [&](auto pred) {
    std::vector<int> p;
    for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
      if (!matched[i] && pred(tracks_[i])) p.push_back(i);
    }
    return p;
  };

  // Stage 1: confident detections against every confirmed track.
  stage(pool_of([](const Track& tr) { return tr.confirmed(); }), &high, cfg_.match_iou);
  // Stage 2: weak detections against tracks seen last frame only.
  stage(pool_of([](const Track& tr) { return tr.state == TrackState::kTracked; }), &low,
        cfg_.low_match_iou);
  // Stage 3: leftover confident detections against tentative tracks.
  stage(pool_of([](const Track& tr) { return tr.state == TrackState::kTentative; }), &high,
        cfg_.tentative_iou);

  std::vector<Track> kept;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track& tr = tracks_[i];
    if (!matched[i]) {
      ++tr.misses;
      if (tr.state == TrackState::kTentative) continue;  // a one-frame ghost
      tr.state = TrackState::kLost;
      if (tr.misses > cfg_.max_age) continue;
    }
    kept.push_back(std::move(tr));
  }
  tracks_ = std::move(kept);
  for (int di : high) {
    if (dets[di].conf < cfg_.new_track_conf) continue;
    Track tr;
    tr.id = next_id_++;
    tr.filter = KalmanBox(dets[di].box);
    tr.det = dets[di];
    tr.det.track_id = tr.id;
    tr.hits = 1;
    tr.first_t = tr.last_t = t;
    tr.state = cfg_.min_hits <= 1 ? TrackState::kTracked : TrackState::kTentative;
    if (tr.confirmed()) out[di].track_id = tr.id;
    tracks_.push_back(std::move(tr));
  }
  return out;
}

}  // namespace doac
