// Profile "paper": the published offline evaluation's policy, step for step
// and number for number (FACTS.md "The published offline evaluation").
// Its commands are the reference's unitless values: Command::yaw_rate holds
// the yaw (+0.15 / -0.15 / 0, times mission.paper.yaw_scale) and
// Command::forward the forward value (0 or 0.10, times forward_scale).
#ifndef DOAC_MISSION_PAPER_CONTROLLER_H_
#define DOAC_MISSION_PAPER_CONTROLLER_H_

#include <optional>
#include <string>

#include "mission/controller.h"
#include "mission/mission_config.h"
#include "mission/pose_vote.h"

namespace doac {

// The box the reference crops and keeps as the previous target for the
// IoU lock: clipped to the frame with its corners truncated to integer
// pixels, int(max(0, min(W-1, x1))), int(max(0, min(W, x2))), the same for y.
// A frame size of 0 leaves the box as it is.
Box ReferenceCropBox(const Box& box, int width, int height);

class PaperController : public Controller {
 public:
  PaperController(const DetectionFilter& filter, const PaperConfig& cfg);
  ControlOutput Step(const FrameInput& frame) override;
  bool Done() const override { return done_; }
  // The frame of the approach's best box (what timeout_best_effort names).
  int64_t HeldCaptureFrame() const override { return has_best_ ? best_frame_ : 0; }
  std::string Name() const override { return "paper"; }

  // For tests and logs.
  int scan_direction() const { return scan_; }
  int approach_steps() const { return steps_; }

 private:
  // Step 4's yaw for a smoothed pose (flips the scan direction for
  // front/back and for "no pose").
  float OrientYaw(std::optional<Pose> smooth);
  void ResetAll();

  DetectionFilter filter_;
  PaperConfig cfg_;
  MissionState state_ = MissionState::kOrient;
  MajorityVote votes_;
  FlagWindow side_;
  std::optional<Box> prev_target_;
  int scan_ = 1;
  int steps_ = 0;
  // The best (largest min side) box of the approach, with its frame.
  bool has_best_ = false;
  Detection best_;
  int64_t best_frame_ = 0;
  bool done_ = false;
};

}  // namespace doac

#endif  // DOAC_MISSION_PAPER_CONTROLLER_H_
