#include "mission/paper_controller.h"

#include <algorithm>

namespace doac {

PaperController::PaperController(const DetectionFilter& filter, const PaperConfig& cfg)
    : filter_(filter), cfg_(cfg), votes_(cfg.vote_window), side_(cfg.side_window) {}

void PaperController::ResetAll() {
  // Everything but the scan direction.
  state_ = MissionState::kOrient;
  votes_.Clear();
  side_.Clear();
  prev_target_.reset();
  steps_ = 0;
  has_best_ = false;
}

float PaperController::OrientYaw(std::optional<Pose> smooth) {
  const float step = static_cast<float>(cfg_.yaw_step);
  if (smooth) {
    switch (*smooth) {
      case Pose::kFrontLeft:
      case Pose::kBackLeft:
        return step;
      case Pose::kFrontRight:
      case Pose::kBackRight:
        return -step;
      case Pose::kLeft:
      case Pose::kRight:
        return 0.f;  // lateral, side window not yet full: wait
      case Pose::kFront:
      case Pose::kBack:
        break;
    }
  }
  // front, back, or no pose at all: reverse the scan and take a step.
  scan_ = -scan_;
  return static_cast<float>(scan_) * step;
}

Box ReferenceCropBox(const Box& b, int width, int height) {
  if (width <= 0 || height <= 0) return b;
  // Python's int() truncates toward zero; every value here is >= 0.
  auto clip = [](float v, int hi) {
    return static_cast<float>(static_cast<int>(std::max(0.f, std::min(static_cast<float>(hi), v))));
  };
  return Box{clip(b.x1, width - 1), clip(b.y1, height - 1), clip(b.x2, width), clip(b.y2, height)};
}

ControlOutput PaperController::Step(const FrameInput& frame) {
  ControlOutput out;
  if (done_) {
    out.state = MissionState::kDone;
    out.note = "done";
    return out;
  }
  const float yaw_scale = static_cast<float>(cfg_.yaw_scale);

  // 1. Candidates.
  std::vector<Detection> cands = filter_.Apply(frame.detections);
  // The reference's boxes come clipped to the frame (ultralytics clips
  // them); clipping again is a no-op for those and makes unclipped boxes
  // behave the same in the lock, the area choice and the capture rules.
  if (frame.width > 0 && frame.height > 0) {
    for (Detection& d : cands) d.box = d.box.Clipped(frame.width, frame.height);
  }
  if (cands.empty()) {
    ResetAll();
    out.state = state_;
    out.cmd.yaw_rate = static_cast<float>(cfg_.yaw_step) * yaw_scale;
    out.note = "no candidate: reset, scan";
    return out;
  }

  // 2. Target lock: best IoU to last frame's target when >= lock_iou, else
  // the largest box. The first of equals wins, as Python's max() does.
  int idx = -1;
  if (prev_target_) {
    float best_iou = -1.f;
    for (int i = 0; i < static_cast<int>(cands.size()); ++i) {
      const float iou = IoU(*prev_target_, cands[i].box);
      if (iou > best_iou) {
        best_iou = iou;
        idx = i;
      }
    }
    if (!(best_iou >= cfg_.lock_iou)) idx = -1;
  }
  if (idx < 0) {
    float best_area = -1.f;
    for (int i = 0; i < static_cast<int>(cands.size()); ++i) {
      if (cands[i].box.area() > best_area) {
        best_area = cands[i].box.area();
        idx = i;
      }
    }
  }
  const Detection& target = cands[idx];
  prev_target_ = ReferenceCropBox(target.box, frame.width, frame.height);
  out.has_target = true;
  out.target_box = target.box;
  out.target_conf = target.conf;
  out.target_cls = target.cls;
  out.target_track = target.track_id;

  // 3. Raw pose, majority vote, side window. A detection without pose
  // probabilities adds nothing to the vote and a "not lateral" flag.
  std::optional<Pose> raw;
  if (target.pose) {
    raw = ArgMax(*target.pose);
    out.pose_probs = *target.pose;
    votes_.Push(*raw);
  }
  side_.Push(raw && IsLateral(*raw));
  const std::optional<Pose> smooth = votes_.Winner();
  const bool smooth_lateral = smooth && IsLateral(*smooth);
  out.pose_raw = raw;
  out.pose_smooth = smooth;

  if (state_ == MissionState::kOrient) {
    // 4. Orient.
    if (side_.CountTrue() >= cfg_.side_needed && smooth_lateral) {
      state_ = MissionState::kApproach;
      out.note = "flank confirmed: approach";
    } else {
      out.cmd.yaw_rate = OrientYaw(smooth) * yaw_scale;
      out.note = "orient";
    }
    out.state = state_;
    return out;
  }

  // 5. Approach.
  if (!smooth_lateral) {
    state_ = MissionState::kOrient;
    side_.Clear();
    steps_ = 0;
    out.cmd.yaw_rate = OrientYaw(smooth) * yaw_scale;
    out.state = state_;
    out.note = "flank lost: orient";
    return out;
  }
  out.cmd.forward = static_cast<float>(cfg_.forward_step * cfg_.forward_scale);
  if (!has_best_ || target.box.min_side() > best_.box.min_side()) {
    has_best_ = true;
    best_ = target;
    best_frame_ = frame.frame_idx;
  }
  ++steps_;
  const Box& b = target.box;
  std::string reason;
  if (b.min_side() >= cfg_.ratio * std::min(frame.width, frame.height)) {
    reason = "ratio_threshold";
  } else if (b.w() >= cfg_.abs_px && b.h() >= cfg_.abs_px) {
    reason = "abs_500x500";
  } else if (steps_ >= cfg_.timeout_steps) {
    reason = "timeout_best_effort";
  }
  out.state = state_;
  out.note = "approach";
  if (reason.empty()) return out;

  // 6. Capture the best box of the approach (for ratio and abs captures
  // that is this frame's box: a bigger earlier box would have fired first).
  CaptureDecision c;
  c.reason = reason;
  c.box = best_.box;
  c.conf = best_.conf;
  c.cls = best_.cls;
  c.track_id = best_.track_id;
  c.pose = *smooth;
  c.probs = best_.pose ? *best_.pose : PoseProbs{};
  c.frame_idx = best_frame_;
  out.capture = c;
  out.cmd = Command{};  // the reference stops on the frame it captures
  out.state = MissionState::kCapture;
  out.note = "capture: " + reason;
  state_ = MissionState::kDone;
  done_ = true;
  return out;
}

}  // namespace doac
