// The mission controller: per-frame perception in, a flight command and
// capture decisions out. The same controller flies in replay, in the
// simulator and live; it never touches torch, video or sockets.
#ifndef DOAC_MISSION_CONTROLLER_H_
#define DOAC_MISSION_CONTROLLER_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "mission/appearance.h"

namespace doac {

// The DOAC stages. kDone: the mission has nothing more to do (the paper
// profile stops at its first capture).
enum class MissionState { kSearch, kOrient, kApproach, kCapture, kHold, kDone };
const char* StateName(MissionState s);  // "SEARCH", "ORIENT", "APPROACH", ...

// A decision to keep the current frame.
struct CaptureDecision {
  std::string reason;  // "ratio_threshold", "abs_500x500", "timeout_best_effort", ...
  Box box;             // the target box to crop (full-frame pixels)
  float conf = 0;
  int cls = 0;
  int track_id = -1;
  Pose pose = Pose::kFront;  // smoothed pose at capture
  PoseProbs probs{};         // pose probabilities behind it
  // The frame `box` was seen in. The current frame, except for the paper's
  // timeout_best_effort, which keeps the best box of the whole approach.
  int64_t frame_idx = 0;
  // The roster's individual (mission/herd_roster.h); -1 where the profile
  // keeps no roster (then the track id stands for the individual).
  int individual = -1;
  // False for an animal captured because it qualified while another was
  // the target (opportunistic capture).
  bool target = true;
};

// Everything the controller decided for one frame. Besides the command it
// carries what events.csv logs, so every front end writes the same log.
struct ControlOutput {
  Command cmd;
  MissionState state = MissionState::kSearch;
  bool has_target = false;
  Box target_box;
  float target_conf = 0;
  int target_cls = -1;
  int target_track = -1;
  std::optional<Pose> pose_raw;     // this frame's classifier pose of the target
  std::optional<Pose> pose_smooth;  // after temporal fusion
  // The probabilities behind pose_smooth (orbit/hover/track: the track's
  // fused probabilities; paper: this frame's raw classifier output).
  std::optional<PoseProbs> pose_probs;
  // Estimated camera-to-target distance (m) from box size, camera and
  // species size; negative when unknown (the paper profile never estimates).
  double target_range_m = -1;
  // Bearing of the target from the camera axis (rad, clockwise positive).
  double target_bearing_rad = 0;
  std::optional<CaptureDecision> capture;
  // Further captures of this frame: other animals that met the capture
  // criteria while they were not the target (target == false). Written
  // like `capture`, after it.
  std::vector<CaptureDecision> also_captured;
  // A disturbance back-off started on this frame (counted in summaries).
  bool backoff = false;
  // The herd survey's current viewpoint (mission/herd_planner.h): where
  // the drone is flying to see `flank` of roster individual `individual`.
  struct Viewpoint {
    double lat_deg = 0, lon_deg = 0;
    Pose flank = Pose::kLeft;
    int individual = -1;
  };
  std::optional<Viewpoint> viewpoint;
  std::string note;  // why, in a few words ("flee: holding", "orbit cw", ...)
  // Crops of this frame the appearance check should look at
  // (mission/appearance.h); the mission loop hands them to the matcher.
  std::vector<AppearanceQuery> appearance;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Processes one frame. Frames arrive in time order.
  virtual ControlOutput Step(const FrameInput& frame) = 0;
  // The decision for a tick without a new frame (live flight between
  // detections): the command for the tracker's boxes predicted to time `t`
  // (the frames' clock, FrameInput::t; not before the last frame's), with
  // `telemetry` the vehicle's newest. Changes nothing in the controller and
  // never captures: captures need a perceived frame with its image. nullopt
  // when this controller does not predict (the loop holds its last command).
  virtual std::optional<ControlOutput> Predict(double t,
                                               const std::optional<Telemetry>& telemetry) const {
    (void)t;
    (void)telemetry;
    return std::nullopt;
  }
  // The earlier frame a later capture of this controller may name instead
  // of its own (CaptureDecision::frame_idx; the paper's timeout keeps the
  // best box of the approach so far), or 0 when none. The mission loop
  // keeps that one frame and its image whatever its age, so the capture has
  // its image however long the approach lasts.
  virtual int64_t HeldCaptureFrame() const { return 0; }
  // True once the mission is finished (no further commands needed).
  virtual bool Done() const = 0;
  // The profile's name: "paper" or "orbit" (or a baseline's).
  virtual std::string Name() const = 0;
  // The herd roster as roster.json holds it (mission/herd_roster.h), and a
  // number that changes whenever it does; null / -1 for profiles without one.
  virtual Json RosterJson() const { return nullptr; }
  virtual int64_t RosterVersion() const { return -1; }
  // A verdict of the appearance check on one of this controller's
  // questions (ControlOutput::appearance), ticks after it was asked.
  virtual void OnAppearance(const AppearanceVerdict& v) { (void)v; }
};

// Builds the controller for `profile` ("paper", "orbit", and the simulator's
// baselines "hover", "track") from the configuration tree (section
// "mission", "species", "camera", "safety"). Throws doac::Error for an
// unknown profile or a bad setting.
std::unique_ptr<Controller> MakeController(const std::string& profile, const Json& config);

}  // namespace doac

#endif  // DOAC_MISSION_CONTROLLER_H_
