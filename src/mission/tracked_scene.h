// The tracked view of the world the flight profiles (orbit, hover, track)
// share: filtered detections -> ByteTrack tracks -> per-track fused pose,
// species, distance, bearing and speed; plus which tracks are done and the
// one capture rule all of them use.
#ifndef DOAC_MISSION_TRACKED_SCENE_H_
#define DOAC_MISSION_TRACKED_SCENE_H_

#include <map>
#include <optional>
#include <set>
#include <string>

#include "core/config.h"
#include "mission/controller.h"
#include "mission/disturbance_guard.h"
#include "mission/mission_config.h"
#include "mission/pose_fusion.h"
#include "mission/species.h"
#include "tracking/byte_tracker.h"

namespace doac {

class TrackedScene {
 public:
  explicit TrackedScene(const Json& config);

  // Tracks one frame. `last_cmd` (SI, body frame) is what the drone was told
  // to fly since the previous frame: the tracker shifts its predictions by
  // the image motion that causes, so ids survive fast turns and track
  // velocities are the animals' own. mission.ego_motion chooses the source:
  // "commands" (default; telemetry with a local position replaces the
  // commanded velocities and yaw rate with what the vehicle reports, the
  // yaw rate from successive headings), "telemetry" (only what the vehicle
  // reports) or "none" (recorded video, which does not move when the
  // controller commands).
  void Update(const FrameInput& frame, const Command& last_cmd);

  // This scene at time `t` (the frames' clock) with no new frame: the
  // tracks predicted to `t` (ByteTracker::Predicted, with the same ego-motion
  // compensation as Update), `telemetry` (the vehicle's newest; none keeps
  // the last frame's) as the current frame's, poses and done marks as they
  // are. Tracks keep their state: a track seen on the last frame still
  // counts as seen, its ControlBox is its detection moved by the track's
  // velocity. For the decision of a tick between detections
  // (Controller::Predict); `*this` is not touched.
  TrackedScene Predicted(double t, const std::optional<Telemetry>& telemetry,
                         const Command& last_cmd) const;

  const std::vector<Track>& tracks() const { return tracker_.tracks(); }
  const Track* Find(int id) const { return tracker_.Find(id); }
  // The fused pose of a track (nullptr before its first classified frame).
  const PoseFusion* Fusion(int id) const;
  const SpeciesProfile& SpeciesOf(const Track& t) const { return species_.ForClass(t.det.cls); }
  const SpeciesProfile& SpeciesOfClass(int cls) const { return species_.ForClass(cls); }
  // The box used for control: this frame's detection, or the prediction
  // while the track is lost.
  Box ControlBox(const Track& t) const;
  double Range(const Track& t) const;      // m, see range_estimate.h
  double Bearing(const Track& t) const;    // rad, clockwise +
  double SpeedBL(const Track& t) const;    // body lengths per second, ego motion removed
  double ImageVxBL(const Track& t) const;  // horizontal part of SpeedBL, signed
  // True when this frame's box of `t` touches the frame edge: it is cut
  // off, so its size and centre move as the animal enters or leaves the
  // view, and its image speed means nothing.
  bool AtFrameEdge(const Track& t) const;
  // True when the guard may judge `t`'s speed: confirmed, seen this frame,
  // at least `min_hits` detections, its box clear of the frame edge.
  bool Judged(const Track& t, int min_hits) const;
  // Speeds of the tracks the guard may judge (Judged).
  std::vector<double> GroupSpeeds(int min_hits) const;

  // The reason `t` qualifies for a capture right now, or "": seen this
  // frame, surface gate passed, this frame's own pose wanted (when
  // mission.pose.raw_must_agree), and the box meets mission.capture.
  std::string CaptureReason(const Track& t) const;
  // The same with `aim` in place of the track's species profile (the
  // orbit profile narrows its surfaces to the flanks still missing).
  std::string CaptureReason(const Track& t, const SpeciesProfile& aim) const;
  CaptureDecision MakeCapture(const Track& t, const std::string& reason) const;
  // The largest not-done track that qualifies, with its reason.
  const Track* BestQualifying(std::string* reason) const;

  bool IsDone(int id) const { return done_.count(id) > 0; }
  void MarkDone(int id) { done_.insert(id); }

  // Fills the target fields of `out` from `t`.
  void Describe(const Track& t, ControlOutput* out) const;

  const FrameInput& frame() const { return frame_; }
  double focal_px() const { return focal_px_; }
  const CameraConfig& camera() const { return camera_; }
  const PoseFusionConfig& pose_config() const { return pose_cfg_; }
  const CaptureCriteria& criteria() const { return criteria_; }

 private:
  // The body-frame motion since the previous frame (ego_) from `last_cmd`
  // and the frame's telemetry; the image motion of a track it causes.
  void UpdateEgo(const FrameInput& frame, const Command& last_cmd);
  CameraMotion Camera() const;

  DetectionFilter filter_;
  ByteTracker tracker_;
  PoseFusionConfig pose_cfg_;
  CaptureCriteria criteria_;
  SpeciesSelector species_;
  CameraConfig camera_;
  std::map<int, PoseFusion> fusion_;
  std::set<int> done_;
  FrameInput frame_;  // current frame without detections
  double focal_px_ = 1;
  Command ego_;  // body-frame motion since the last frame
  enum class EgoSource { kCommands, kTelemetry, kNone } ego_source_ = EgoSource::kCommands;
  double prev_yaw_ = 0, prev_t_ = 0, prev_tel_t_ = -1e18;
  bool has_prev_yaw_ = false;
};

}  // namespace doac

#endif  // DOAC_MISSION_TRACKED_SCENE_H_
