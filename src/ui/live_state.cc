#include "ui/live_state.h"

#include <chrono>
#include <cmath>
#include <filesystem>

namespace doac::ui {
namespace {

Json CommandJson(const Command& c) {
  return Json{{"forward", c.forward},
              {"lateral", c.lateral},
              {"vertical", c.vertical},
              {"yaw_rate", c.yaw_rate}};
}

Json ProbsJson(const PoseProbs& p) {
  Json j = Json::object();
  for (Pose q : AllPoses()) j[PoseName(q)] = p[static_cast<int>(q)];
  return j;
}

// Finite numbers only: JSON has no NaN.
Json Num(double v) { return std::isfinite(v) ? Json(v) : Json(); }

Json TelemetryView(const Telemetry& t) {
  Json j = Json::object();
  j["alt_rel_m"] = Num(t.alt_rel_m);
  j["alt_abs_m"] = Num(t.alt_abs_m);
  if (t.has_local) {
    j["speed_mps"] = Num(std::hypot(t.vn, t.ve));
    j["climb_mps"] = Num(-t.vd);
  }
  if (t.has_gps) {
    j["lat_deg"] = Num(t.lat_deg);
    j["lon_deg"] = Num(t.lon_deg);
  }
  j["heading_deg"] = Num(std::fmod(t.yaw_rad * 180 / M_PI + 360.0, 360.0));
  j["gimbal_pitch_deg"] = Num(t.gimbal_pitch_deg);
  j["battery_pct"] = Num(100.0 * t.battery_frac);
  return j;
}

}  // namespace

LiveState::LiveState(LiveStateOptions opts)
    : opts_(opts), hold_(opts.hold_flag ? opts.hold_flag : &own_hold_) {}

void LiveState::PublishFrame(LiveFrame frame) {
  // Everything that takes time happens before the lock.
  std::vector<MissionEvent> events = detector_.OnFrame(frame);
  std::optional<PlanPoint> drone, target;
  double yaw = 0;
  if (frame.telemetry) {
    drone = plan_frame_.Locate(*frame.telemetry);
    yaw = frame.telemetry->yaw_rad;
    if (drone && frame.out.has_target) {
      target = TargetOnPlan(*drone, yaw, frame.out.target_range_m, frame.out.target_bearing_rad);
    }
  }
  const int track = frame.out.target_track;
  const double t = frame.t;
  std::optional<Json> roster;
  if (frame.roster.is_object()) roster = RosterOnPlan(frame.roster, plan_frame_);
  LiveFrame old;
  {
    std::lock_guard<std::mutex> lock(mu_);
    old = std::move(latest_);
    latest_ = std::move(frame);
    ++seq_;
    ++frames_;
    for (const MissionEvent& e : events) AddEventLocked(e);
    if (drone) {
      drone_ = drone;
      drone_yaw_ = yaw;
      if (track_.empty() || std::hypot(track_.back().n - drone->n, track_.back().e - drone->e) >=
                                opts_.track_step_m) {
        track_.push_back(*drone);
        if (track_.size() > opts_.max_track_points) {
          // Thin to every other point: the track keeps its whole extent.
          std::vector<PlanPoint> thin;
          for (size_t i = 0; i < track_.size(); i += 2) thin.push_back(track_[i]);
          thin.push_back(track_.back());
          track_ = std::move(thin);
        }
      }
    }
    if (target) animals_[track] = Json{{"n", target->n}, {"e", target->e}, {"t", t}};
    if (roster) roster_animals_ = std::move(*roster);
  }
  cv_.notify_all();
}

void LiveState::PublishCapture(const CaptureRecord& rec, const CaptureFiles& files) {
  const MissionEvent e = detector_.OnCapture(rec);
  Json j = CaptureWriter::RecordJson(rec, files);
  if (rec.telemetry) {
    if (auto p = plan_frame_.Locate(*rec.telemetry)) j["plan"] = ui::PlanJson(*p);
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (rec.track_id >= 0 && animals_.count(rec.track_id)) {
      j["plan_animal"] = animals_[rec.track_id];
    }
    j["index"] = static_cast<int64_t>(captures_.size()) + 1;
    if (captures_.size() < opts_.max_captures) captures_.push_back(std::move(j));
    for (const std::string* p : {&files.frame_jpg, &files.crop_jpg}) {
      if (!p->empty()) files_[std::filesystem::path(*p).filename().string()] = *p;
    }
    AddEventLocked(e);
  }
  cv_.notify_all();
}

void LiveState::PublishEnd(double t, const std::string& reason) {
  const MissionEvent e = detector_.OnEnd(t, reason);
  {
    std::lock_guard<std::mutex> lock(mu_);
    ended_ = true;
    end_reason_ = reason;
    AddEventLocked(e);
  }
  cv_.notify_all();
}

void LiveState::AddEventLocked(const MissionEvent& e) {
  Json j = e.ToJson();
  j["seq"] = ++event_seq_;
  events_.push_back(std::move(j));
  while (events_.size() > opts_.max_events) events_.pop_front();
}

void LiveState::RequestHold(bool hold) { hold_->store(hold); }

uint64_t LiveState::frame_seq() const {
  std::lock_guard<std::mutex> lock(mu_);
  return seq_;
}

bool LiveState::WaitForFrame(uint64_t seq, double timeout_s) const {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
               [&] { return seq_ > seq || ended_ || closed_; });
  return seq_ > seq;
}

LiveFrame LiveState::LatestFrame(uint64_t* seq) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (seq) *seq = seq_;
  return latest_;
}

Json LiveState::StateJson() const {
  std::lock_guard<std::mutex> lock(mu_);
  const LiveFrame& f = latest_;
  const ControlOutput& o = f.out;
  Json j = Json::object();
  j["seq"] = seq_;
  j["frame"] = f.frame_idx;
  j["t"] = f.t;
  j["frames"] = frames_;
  j["state"] = seq_ ? StateName(o.state) : "WAITING";
  j["note"] = o.note;
  j["hold_requested"] = hold_->load();
  j["holding"] = f.hold;
  j["ended"] = ended_;
  j["end_reason"] = end_reason_;
  j["detections"] = f.detections.size();
  if (o.has_target) {
    Json t = Json::object();
    t["track"] = o.target_track;
    t["box"] = {o.target_box.x1, o.target_box.y1, o.target_box.x2, o.target_box.y2};
    t["conf"] = o.target_conf;
    t["cls"] = o.target_cls;
    t["pose_raw"] = o.pose_raw ? Json(PoseName(*o.pose_raw)) : Json();
    t["pose"] = o.pose_smooth ? Json(PoseName(*o.pose_smooth)) : Json();
    t["probs"] = o.pose_probs ? ProbsJson(*o.pose_probs) : Json();
    t["range_m"] = o.target_range_m >= 0 ? Json(o.target_range_m) : Json();
    t["bearing_deg"] = Num(o.target_bearing_rad * 180 / M_PI);
    j["target"] = t;
  } else {
    j["target"] = Json();
  }
  j["command"] = CommandJson(f.sent);
  j["asked"] = CommandJson(o.cmd);
  j["telemetry"] = f.telemetry ? TelemetryView(*f.telemetry) : Json();
  j["failsafe"] = f.failsafe;
  j["link"] = Json{{"connected", f.link.connected},
                   {"armed", f.link.armed},
                   {"in_control", f.link.in_control},
                   {"mode", f.link.mode}};
  j["frames_dropped"] = f.frames_dropped;
  j["latency_ms"] = f.latency_ms >= 0 ? Json(f.latency_ms) : Json();
  j["captures"] = captures_.size();
  j["event_seq"] = event_seq_;
  return j;
}

Json LiveState::EventsJson(int64_t after) const {
  std::lock_guard<std::mutex> lock(mu_);
  Json out = Json::array();
  for (const Json& e : events_) {
    if (e["seq"].get<int64_t>() > after) out.push_back(e);
  }
  return out;
}

Json LiveState::PlanJson() const {
  std::lock_guard<std::mutex> lock(mu_);
  Json track = Json::array();
  for (const PlanPoint& p : track_) track.push_back({p.n, p.e});
  if (drone_) track.push_back({drone_->n, drone_->e});
  // The herd roster's individuals where the profile keeps one; else the
  // target's estimated positions by track.
  Json animals = roster_animals_;
  if (animals.empty()) {
    for (const auto& [id, a] : animals_) {
      Json x = a;
      x["track"] = id;
      animals.push_back(x);
    }
  }
  Json pins = Json::array();
  for (const Json& c : captures_) {
    if (!c.contains("plan")) continue;
    Json p = c["plan"];
    p["index"] = c["index"];
    p["track"] = c["track_id"];
    if (c.contains("plan_animal")) p["animal"] = c["plan_animal"];
    pins.push_back(p);
  }
  Json j{{"track", track}, {"animals", animals}, {"pins", pins}};
  j["drone"] = drone_ ? Json{{"n", drone_->n}, {"e", drone_->e}, {"yaw", drone_yaw_}} : Json();
  return j;
}

Json LiveState::CapturesJson() const {
  std::lock_guard<std::mutex> lock(mu_);
  return Json(captures_);
}

std::string LiveState::CaptureFilePath(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = files_.find(name);
  return it == files_.end() ? "" : it->second;
}

bool LiveState::ended() const {
  std::lock_guard<std::mutex> lock(mu_);
  return ended_;
}

void LiveState::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
  }
  cv_.notify_all();
}

}  // namespace doac::ui
