#include "mission/baselines.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "tracking/target_select.h"

namespace doac {
namespace {

// Captures the best qualifying animal, if any; describes it or the largest.
void CaptureAny(TrackedScene* scene, ControlOutput* out) {
  std::string reason;
  if (const Track* q = scene->BestQualifying(&reason)) {
    scene->Describe(*q, out);
    out->capture = scene->MakeCapture(*q, reason);
    out->state = MissionState::kCapture;
    out->note = "capture: " + reason;
    scene->MarkDone(q->id);
  } else if (const Track* big = LargestTrack(scene->tracks())) {
    scene->Describe(*big, out);
  }
}

}  // namespace

ControlOutput HoverController::Step(const FrameInput& frame) {
  ControlOutput out;
  scene_.Update(frame, Command());
  out.state = MissionState::kHold;
  out.note = "hover";
  CaptureAny(&scene_, &out);
  return out;
}

TrackBaselineConfig TrackBaselineFromConfig(const Json& config) {
  const Json& m = GetSection(config, "mission", "");
  const Json& s = GetSection(m, "track", "mission");
  const std::string w = "mission.track";
  TrackBaselineConfig c;
  c.target_side_px = GetNumber(s, "target_side_px", c.target_side_px, w);
  c.tolerance = GetNumber(s, "tolerance", c.tolerance, w);
  c.centre_band = GetNumber(s, "centre_band", c.centre_band, w);
  c.speed_mps = GetNumber(s, "speed_mps", c.speed_mps, w);
  c.yaw_gain = GetNumber(s, "yaw_gain", c.yaw_gain, w);
  if (!(c.target_side_px > 0)) throw Error(w + ".target_side_px: must be positive");
  if (!(c.tolerance >= 0 && c.tolerance < 1)) throw Error(w + ".tolerance: must be in [0, 1)");
  if (!(c.centre_band > 0 && c.centre_band <= 1)) {
    throw Error(w + ".centre_band: must be in (0, 1]");
  }
  if (c.speed_mps < 0) throw Error(w + ".speed_mps: must not be negative");
  return c;
}

TrackController::TrackController(const Json& config)
    : cfg_(TrackBaselineFromConfig(config)),
      limits_(OrbitConfigFromConfig(config)),
      scene_(config) {}

ControlOutput TrackController::Step(const FrameInput& frame) {
  scene_.Update(frame, last_cmd_);
  stepped_ = true;
  return Decide();
}

std::optional<ControlOutput> TrackController::Predict(
    double t, const std::optional<Telemetry>& telemetry) const {
  if (!stepped_) return std::nullopt;
  TrackController c = *this;
  c.scene_ = scene_.Predicted(t, telemetry, last_cmd_);
  ControlOutput out = c.Decide();
  out.capture.reset();  // captures wait for a perceived frame
  return out;
}

ControlOutput TrackController::Decide() {
  ControlOutput out;
  const FrameInput& frame = scene_.frame();
  const HerdStats herd = Herd(scene_.tracks());
  if (herd.count == 0) {
    out.state = MissionState::kSearch;
    out.note = "no herd";
    last_cmd_ = Command();
    return out;
  }
  out.state = MissionState::kApproach;
  out.note = "track herd";
  // Yaw only when the centroid leaves the centre band.
  const double half_band = 0.5 * cfg_.centre_band * frame.width;
  const double dx = herd.cx - 0.5 * frame.width;
  if (std::abs(dx) > half_band) {
    out.cmd.yaw_rate = static_cast<float>(cfg_.yaw_gain * std::atan(dx / scene_.focal_px()));
  }
  // Size band, and never inside the standoff of the nearest animal.
  double nearest = std::numeric_limits<double>::infinity();
  for (const Track& t : scene_.tracks()) {
    if (t.confirmed() && t.updated()) nearest = std::min(nearest, scene_.Range(t));
  }
  float forward = 0;
  if (herd.mean_long_side < (1 - cfg_.tolerance) * cfg_.target_side_px) {
    forward = static_cast<float>(cfg_.speed_mps);
  } else if (herd.mean_long_side > (1 + cfg_.tolerance) * cfg_.target_side_px) {
    forward = -static_cast<float>(cfg_.speed_mps);
  }
  if (std::isfinite(nearest) && nearest - limits_.standoff_m < 1.0) {
    forward = nearest < limits_.standoff_m ? -static_cast<float>(limits_.max_backoff_mps)
                                           : std::min(forward, 0.f);
  }
  out.cmd.forward = forward;
  CaptureAny(&scene_, &out);
  out.cmd = LimitCommand(out.cmd, limits_);
  last_cmd_ = out.cmd;
  return out;
}

}  // namespace doac
