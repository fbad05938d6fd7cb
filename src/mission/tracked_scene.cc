#include "mission/tracked_scene.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "mission/range_estimate.h"
#include "tracking/target_select.h"

namespace doac {

TrackedScene::TrackedScene(const Json& config)
    : filter_(DetectionFilterFromConfig(config)),
      tracker_(TrackerConfigFromConfig(config)),
      pose_cfg_(PoseFusionConfigFromConfig(config)),
      criteria_(CaptureCriteriaFromConfig(config)),
      species_(SpeciesSelector::FromConfig(config)),
      camera_(CameraFromConfig(config)) {
  const Json& m = GetSection(config, "mission", "");
  const std::string ego = GetString(m, "ego_motion", "commands", "mission");
  if (ego == "commands") {
    ego_source_ = EgoSource::kCommands;
  } else if (ego == "telemetry") {
    ego_source_ = EgoSource::kTelemetry;
  } else if (ego == "none") {
    ego_source_ = EgoSource::kNone;
  } else {
    throw Error("mission.ego_motion: expected commands, telemetry or none, got \"" + ego + "\"");
  }
}

void TrackedScene::UpdateEgo(const FrameInput& frame, const Command& last_cmd) {
  // What moved the camera since the last frame: the commands, or what the
  // vehicle reports (velocities, and the yaw rate from successive headings).
  ego_ = ego_source_ == EgoSource::kCommands ? last_cmd : Command();
  if (ego_source_ != EgoSource::kNone && frame.telemetry && frame.telemetry->has_local) {
    const Telemetry& t = *frame.telemetry;
    const double c = std::cos(t.yaw_rad), s = std::sin(t.yaw_rad);
    ego_.forward = static_cast<float>(t.vn * c + t.ve * s);
    ego_.lateral = static_cast<float>(-t.vn * s + t.ve * c);
    ego_.vertical = static_cast<float>(t.vd);
    // The yaw rate the vehicle really flew, from successive headings (the
    // command's is what it was told; the airframe lags it). With commands
    // as the source only across a fresh report (a vehicle that reports
    // slower than the frames come repeats its heading): over its own time.
    const bool fresh = t.t > prev_tel_t_;
    if (ego_source_ == EgoSource::kTelemetry && has_prev_yaw_ && frame.t > prev_t_) {
      ego_.yaw_rate =
          static_cast<float>(std::remainder(t.yaw_rad - prev_yaw_, 2 * M_PI) / (frame.t - prev_t_));
    } else if (ego_source_ == EgoSource::kCommands && has_prev_yaw_ && fresh &&
               t.t - prev_tel_t_ < 0.2 && frame.t > prev_t_) {
      ego_.yaw_rate =
          static_cast<float>(std::remainder(t.yaw_rad - prev_yaw_, 2 * M_PI) / (t.t - prev_tel_t_));
    }
    prev_yaw_ = t.yaw_rad;
    prev_tel_t_ = t.t;
    has_prev_yaw_ = true;
  }
  prev_t_ = frame.t;
}

CameraMotion TrackedScene::Camera() const {
  // Camera-motion compensation: yawing right or sliding right moves the
  // scene left in the image; moving along the optical axis pushes it out
  // from the centre. A camera pitched down by p (telemetry's gimbal pitch)
  // sees forward flight partly across its axis (the scene slides down the
  // image by f v sin p / r) and climbing as the scene sliding down too
  // (f v_up cos p / r); a yaw moves it by f cos p - y sin p per radian.
  const double pitch = frame_.telemetry ? -frame_.telemetry->gimbal_pitch_deg * M_PI / 180 : 0;
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  return [this, cp, sp](const Track& tr, double dt) {
    const Box b = tr.box();
    const double range = Range(tr);
    const double inv = std::isfinite(range) && range > 0.1 ? 1.0 / range : 0.0;
    const double x = b.cx() - 0.5 * frame_.width, y = b.cy() - 0.5 * frame_.height;
    const double along = (ego_.forward * cp + ego_.vertical * sp) * inv;
    // A yaw moves a point f cos(p) - y sin(p) pixels per radian: less below the centre.
    const double vx =
        -ego_.yaw_rate * (focal_px_ * cp - y * sp) - focal_px_ * ego_.lateral * inv + x * along;
    const double vy = focal_px_ * (ego_.forward * sp - ego_.vertical * cp) * inv + y * along;
    return std::make_pair(vx * dt, vy * dt);
  };
}

void TrackedScene::Update(const FrameInput& frame, const Command& last_cmd) {
  frame_ = frame;
  frame_.detections.clear();
  focal_px_ = FrameFocalPx(camera_, frame.width);
  UpdateEgo(frame, last_cmd);
  tracker_.Update(filter_.Apply(frame.detections), frame.t, Camera());
  std::map<int, PoseFusion> kept;
  for (const Track& t : tracker_.tracks()) {
    auto it = fusion_.find(t.id);
    PoseFusion f = it != fusion_.end() ? it->second : PoseFusion(pose_cfg_.decay_s);
    if (t.updated() && t.det.pose) f.Add(*t.det.pose, frame.t);
    kept.emplace(t.id, f);
  }
  fusion_ = std::move(kept);
}

TrackedScene TrackedScene::Predicted(double t, const std::optional<Telemetry>& telemetry,
                                     const Command& last_cmd) const {
  TrackedScene s = *this;
  FrameInput now = frame_;
  now.t = std::max(t, frame_.t);
  if (telemetry) now.telemetry = telemetry;
  s.frame_ = now;
  // Ego motion over the gap as Update would see it on a frame at `t`.
  s.UpdateEgo(now, last_cmd);
  s.tracker_ = tracker_.Predicted(now.t, s.Camera());
  return s;
}

const PoseFusion* TrackedScene::Fusion(int id) const {
  const auto it = fusion_.find(id);
  return it == fusion_.end() || it->second.count() == 0 ? nullptr : &it->second;
}

Box TrackedScene::ControlBox(const Track& t) const { return t.updated() ? t.det.box : t.box(); }

double TrackedScene::Range(const Track& t) const {
  return EstimateRange(ControlBox(t), SpeciesOf(t), focal_px_, frame_.height, frame_.telemetry);
}

double TrackedScene::Bearing(const Track& t) const {
  return BearingRad(ControlBox(t), frame_.width, focal_px_);
}

double TrackedScene::ImageVxBL(const Track& t) const {
  return t.vx() / std::max<double>(t.box().max_side(), 1.0);
}

double TrackedScene::SpeedBL(const Track& t) const { return SpeedBodyLengths(t); }

bool TrackedScene::Judged(const Track& t, int min_hits) const {
  return t.confirmed() && t.updated() && t.hits >= min_hits && !AtFrameEdge(t);
}

bool TrackedScene::AtFrameEdge(const Track& t) const {
  const Box& b = t.det.box;
  const double m = 0.01 * std::min(frame_.width, frame_.height);
  return b.x1 <= m || b.y1 <= m || b.x2 >= frame_.width - m || b.y2 >= frame_.height - m;
}

std::vector<double> TrackedScene::GroupSpeeds(int min_hits) const {
  std::vector<double> out;
  for (const Track& t : tracker_.tracks()) {
    if (Judged(t, min_hits)) out.push_back(SpeedBL(t));
  }
  return out;
}

std::string TrackedScene::CaptureReason(const Track& t) const {
  return CaptureReason(t, SpeciesOf(t));
}

std::string TrackedScene::CaptureReason(const Track& t, const SpeciesProfile& s) const {
  if (!t.confirmed() || !t.updated() || IsDone(t.id)) return "";
  const PoseFusion* f = Fusion(t.id);
  if (!f || !SurfaceGate(*f, s, pose_cfg_, false)) return "";
  if (pose_cfg_.raw_must_agree && t.det.pose && !s.Wants(ArgMax(*t.det.pose))) return "";
  return criteria_.Reason(t.det.box, frame_.width, frame_.height);
}

CaptureDecision TrackedScene::MakeCapture(const Track& t, const std::string& reason) const {
  CaptureDecision c;
  c.reason = reason;
  c.box = t.det.box;
  c.conf = t.det.conf;
  c.cls = t.det.cls;
  c.track_id = t.id;
  if (const PoseFusion* f = Fusion(t.id)) {
    c.probs = f->probs();
    c.pose = f->best();
  }
  c.frame_idx = frame_.frame_idx;
  return c;
}

const Track* TrackedScene::BestQualifying(std::string* reason) const {
  const Track* best = nullptr;
  for (const Track& t : tracker_.tracks()) {
    const std::string r = CaptureReason(t);
    if (r.empty()) continue;
    if (!best || t.det.box.area() > best->det.box.area()) {
      best = &t;
      if (reason) *reason = r;
    }
  }
  return best;
}

void TrackedScene::Describe(const Track& t, ControlOutput* out) const {
  out->has_target = true;
  out->target_box = ControlBox(t);
  out->target_conf = t.updated() ? t.det.conf : 0.f;
  out->target_cls = t.det.cls;
  out->target_track = t.id;
  if (t.updated() && t.det.pose) out->pose_raw = ArgMax(*t.det.pose);
  if (const PoseFusion* f = Fusion(t.id)) {
    out->pose_smooth = f->best();
    out->pose_probs = f->probs();
  }
  out->target_range_m = Range(t);
  out->target_bearing_rad = Bearing(t);
}

}  // namespace doac
