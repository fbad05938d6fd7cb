#include "mission/paper_controller.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "mission/test_util.h"

namespace doac {
namespace {

using testing::BoxAt;
using testing::Det;
using testing::Frame;

constexpr float kStep = 0.15f;

class PaperTest : public ::testing::Test {
 protected:
  void SetUp() override { Make(Json::object()); }
  void Make(const Json& cfg) { c_ = MakeController("paper", cfg); }
  // One frame with a single 100x80 box at the centre showing `pose`.
  ControlOutput One(std::optional<Pose> pose, float w = 100, float h = 80) {
    return c_->Step(Frame(++idx_, {Det(BoxAt(1920, 1080, w, h), pose)}));
  }
  ControlOutput Empty() { return c_->Step(Frame(++idx_, {})); }
  // Drives the controller into APPROACH with five lateral frames.
  void ToApproach(Pose p = Pose::kLeft) {
    for (int i = 0; i < 4; ++i) ASSERT_EQ(One(p).state, MissionState::kOrient);
    ASSERT_EQ(One(p).state, MissionState::kApproach);
  }
  std::unique_ptr<Controller> c_;
  int64_t idx_ = 0;
};

TEST_F(PaperTest, NameAndFactory) {
  EXPECT_EQ(c_->Name(), "paper");
  EXPECT_FALSE(c_->Done());
  EXPECT_THROW(MakeController("nope", Json::object()), Error);
  EXPECT_THROW(MakeController("paper", ParseConfigText("mission: {paper: {vote_window: 0}}", "t")),
               Error);
  EXPECT_THROW(MakeController("paper", ParseConfigText("mission: {conf_threshold: x}", "t")),
               Error);
}

TEST_F(PaperTest, NoCandidateYawsPlusWithoutForward) {
  const ControlOutput o = Empty();
  EXPECT_FALSE(o.has_target);
  EXPECT_EQ(o.state, MissionState::kOrient);
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, kStep);
  EXPECT_FLOAT_EQ(o.cmd.forward, 0.f);
  EXPECT_FALSE(o.capture.has_value());
}

TEST_F(PaperTest, DetectionsBelowThresholdAreNoCandidates) {
  ControlOutput o = c_->Step(Frame(1, {Det(BoxAt(500, 500, 100, 100), Pose::kFront, 0.249f)}));
  EXPECT_FALSE(o.has_target);
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, kStep);
  o = c_->Step(Frame(2, {Det(BoxAt(500, 500, 100, 100), Pose::kFront, 0.25f)}));
  EXPECT_TRUE(o.has_target);
}

TEST_F(PaperTest, ClassFilterDropsOtherClasses) {
  Make(ParseConfigText("mission: {classes: [zebra], class_names: [giraffe, zebra]}", "t"));
  ControlOutput o = c_->Step(Frame(1, {Det(BoxAt(500, 500, 300, 300), Pose::kLeft, 0.9f, 0),
                                       Det(BoxAt(2000, 500, 100, 100), Pose::kLeft, 0.9f, 1)}));
  ASSERT_TRUE(o.has_target);
  EXPECT_EQ(o.target_cls, 1);
  EXPECT_THROW(MakeController("paper", ParseConfigText("mission: {classes: [lion]}", "t")), Error);
}

TEST_F(PaperTest, LargestAreaWithoutPreviousTarget) {
  const ControlOutput o = c_->Step(Frame(
      1, {Det(BoxAt(500, 500, 100, 100), Pose::kLeft), Det(BoxAt(2000, 900, 150, 90), Pose::kLeft),
          Det(BoxAt(3000, 900, 120, 100), Pose::kLeft)}));
  EXPECT_FLOAT_EQ(o.target_box.cx(), 2000);
}

TEST_F(PaperTest, LockKeepsTargetWhenIoUAtLeastThreshold) {
  c_->Step(Frame(1, {Det(BoxAt(500, 500, 100, 100), Pose::kLeft)}));
  // The old target moved 20 px (IoU 0.67); a much bigger animal appeared.
  const ControlOutput o = c_->Step(Frame(2, {Det(BoxAt(2000, 900, 400, 400), Pose::kLeft),
                                             Det(BoxAt(520, 500, 100, 100), Pose::kLeft)}));
  EXPECT_FLOAT_EQ(o.target_box.cx(), 520);
}

TEST_F(PaperTest, LockReleasedBelowThresholdPicksLargest) {
  c_->Step(Frame(1, {Det(BoxAt(500, 500, 100, 100), Pose::kLeft)}));
  // Moved 60 px: IoU = 40/160 = 0.25 < 0.3.
  const ControlOutput o = c_->Step(Frame(2, {Det(BoxAt(560, 500, 100, 100), Pose::kLeft),
                                             Det(BoxAt(2000, 900, 120, 120), Pose::kLeft)}));
  EXPECT_FLOAT_EQ(o.target_box.cx(), 2000);
}

// The reference keeps the crop box as the previous target: clipped, its
// corners truncated to integer pixels. Against the float box the shifted
// candidate overlaps by 1 px of 3 (IoU 0.33, locked); against the truncated
// box [10, 12] only by 0.1 px (IoU 0.03), so the lock is released and the
// largest box wins.
TEST_F(PaperTest, LockComparesWithTheTruncatedCropBox) {
  c_->Step(Frame(1, {Det(Box{10.9f, 0, 12.9f, 50}, Pose::kLeft)}));
  const ControlOutput o = c_->Step(Frame(
      2, {Det(Box{11.9f, 0, 13.9f, 50}, Pose::kLeft), Det(Box{100, 0, 104, 50}, Pose::kLeft)}));
  EXPECT_FLOAT_EQ(o.target_box.x1, 100);
  // Off the frame's edges: x1 at most W-1, x2 at most W, nothing below 0.
  const Box b = ReferenceCropBox(Box{-5.5f, 2.7f, 700.2f, 481.f}, 640, 480);
  EXPECT_FLOAT_EQ(b.x1, 0);
  EXPECT_FLOAT_EQ(b.y1, 2);
  EXPECT_FLOAT_EQ(b.x2, 640);
  EXPECT_FLOAT_EQ(b.y2, 480);
  EXPECT_FLOAT_EQ(ReferenceCropBox(Box{700, 500, 800, 600}, 640, 480).x1, 639);
}

TEST_F(PaperTest, LockPicksHighestIoU) {
  c_->Step(Frame(1, {Det(BoxAt(500, 500, 100, 100), Pose::kLeft)}));
  const ControlOutput o = c_->Step(Frame(2, {Det(BoxAt(530, 500, 100, 100), Pose::kLeft),
                                             Det(BoxAt(510, 500, 100, 100), Pose::kLeft)}));
  EXPECT_FLOAT_EQ(o.target_box.cx(), 510);
}

TEST_F(PaperTest, OrientYawTable) {
  struct Row {
    Pose pose;
    float yaw;
  };
  for (const Row& r :
       {Row{Pose::kFrontLeft, kStep}, Row{Pose::kBackLeft, kStep}, Row{Pose::kFrontRight, -kStep},
        Row{Pose::kBackRight, -kStep}, Row{Pose::kLeft, 0.f}, Row{Pose::kRight, 0.f}}) {
    Make(Json::object());
    const ControlOutput o = One(r.pose);
    EXPECT_EQ(o.state, MissionState::kOrient) << PoseName(r.pose);
    EXPECT_FLOAT_EQ(o.cmd.yaw_rate, r.yaw) << PoseName(r.pose);
    EXPECT_FLOAT_EQ(o.cmd.forward, 0.f);
    EXPECT_EQ(o.pose_raw, r.pose);
    EXPECT_EQ(o.pose_smooth, r.pose);
  }
}

TEST_F(PaperTest, FrontAndBackFlipTheScanEachFrame) {
  EXPECT_FLOAT_EQ(One(Pose::kFront).cmd.yaw_rate, -kStep);  // starts +1, flips first
  EXPECT_EQ(static_cast<PaperController*>(c_.get())->scan_direction(), -1);
  EXPECT_FLOAT_EQ(One(Pose::kFront).cmd.yaw_rate, kStep);
  EXPECT_FLOAT_EQ(One(Pose::kBack).cmd.yaw_rate, -kStep);
}

TEST_F(PaperTest, NoPoseIsNotLateralAndScans) {
  const ControlOutput o = One(std::nullopt);
  EXPECT_TRUE(o.has_target);
  EXPECT_FALSE(o.pose_raw.has_value());
  EXPECT_FALSE(o.pose_smooth.has_value());
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, -kStep);
  // Four lefts plus a no-pose frame: the vote is left, but only 4 flags.
  for (int i = 0; i < 4; ++i) One(Pose::kLeft);
  const ControlOutput p = One(std::nullopt);
  EXPECT_EQ(p.pose_smooth, Pose::kLeft);
  EXPECT_EQ(p.state, MissionState::kOrient);
  EXPECT_EQ(One(Pose::kLeft).state, MissionState::kApproach);
}

TEST_F(PaperTest, SmoothedPoseDrivesYaw) {
  for (int i = 0; i < 3; ++i) One(Pose::kFrontRight);
  // Raw front-left, but the majority is still front-right: yaw -0.15.
  const ControlOutput o = One(Pose::kFrontLeft);
  EXPECT_EQ(o.pose_raw, Pose::kFrontLeft);
  EXPECT_EQ(o.pose_smooth, Pose::kFrontRight);
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, -kStep);
}

TEST_F(PaperTest, FiveLateralFramesSwitchToApproachWithoutMotion) {
  for (int i = 0; i < 4; ++i) {
    const ControlOutput o = One(Pose::kRight);
    EXPECT_EQ(o.state, MissionState::kOrient);
    EXPECT_TRUE(o.cmd.IsZero());
  }
  const ControlOutput o = One(Pose::kRight);
  EXPECT_EQ(o.state, MissionState::kApproach);
  EXPECT_TRUE(o.cmd.IsZero());
  EXPECT_EQ(static_cast<PaperController*>(c_.get())->approach_steps(), 0);
  // The next lateral frame moves forward.
  const ControlOutput n = One(Pose::kRight);
  EXPECT_FLOAT_EQ(n.cmd.forward, 0.10f);
  EXPECT_FLOAT_EQ(n.cmd.yaw_rate, 0.f);
  EXPECT_EQ(static_cast<PaperController*>(c_.get())->approach_steps(), 1);
}

TEST_F(PaperTest, SideWindowIsSevenFramesWide) {
  // L L F L L F L: 5 lateral in the last 7, vote over F L L F L = left.
  const Pose seq[] = {Pose::kLeft, Pose::kLeft, Pose::kFront,
                      Pose::kLeft, Pose::kLeft, Pose::kFront};
  for (Pose p : seq) EXPECT_EQ(One(p).state, MissionState::kOrient);
  EXPECT_EQ(One(Pose::kLeft).state, MissionState::kApproach);
  // With an 8th frame in between, the oldest left falls out of the window.
  Make(Json::object());
  for (Pose p : {Pose::kLeft, Pose::kFront, Pose::kLeft, Pose::kFront, Pose::kLeft, Pose::kLeft,
                 Pose::kFront}) {
    EXPECT_EQ(One(p).state, MissionState::kOrient);
  }
  // Window now F L F L L F L: 4 lateral.
  EXPECT_EQ(One(Pose::kLeft).state, MissionState::kOrient);
}

TEST_F(PaperTest, FullSideWindowStillNeedsALateralVote) {
  // L L F L R F L: 5 lateral flags in the window of 7, but the vote over
  // F L R F L ties front and left at 2 and front appeared first: no approach,
  // and front flips the scan.
  for (Pose p : {Pose::kLeft, Pose::kLeft, Pose::kFront, Pose::kLeft, Pose::kRight, Pose::kFront})
    One(p);
  const int scan = static_cast<PaperController*>(c_.get())->scan_direction();
  const ControlOutput o = One(Pose::kLeft);
  EXPECT_EQ(o.pose_smooth, Pose::kFront);
  EXPECT_EQ(o.state, MissionState::kOrient);
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, -scan * kStep);
}

TEST_F(PaperTest, MixedFlanksCountAsLateral) {
  // L R L R L: 5 lateral flags, vote left (3 of 5) -> approach.
  for (Pose p : {Pose::kLeft, Pose::kRight, Pose::kLeft, Pose::kRight}) One(p);
  EXPECT_EQ(One(Pose::kLeft).state, MissionState::kApproach);
}

TEST_F(PaperTest, ApproachLosesFlankBackToOrient) {
  ToApproach();
  One(Pose::kLeft);
  One(Pose::kLeft);
  EXPECT_EQ(static_cast<PaperController*>(c_.get())->approach_steps(), 2);
  // Three front-right frames: the vote becomes front-right on the third.
  EXPECT_EQ(One(Pose::kFrontRight).state, MissionState::kApproach);
  EXPECT_EQ(One(Pose::kFrontRight).state, MissionState::kApproach);
  const ControlOutput o = One(Pose::kFrontRight);
  EXPECT_EQ(o.state, MissionState::kOrient);
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, -kStep);
  EXPECT_FLOAT_EQ(o.cmd.forward, 0.f);
  EXPECT_EQ(static_cast<PaperController*>(c_.get())->approach_steps(), 0);
  // The side window was cleared: the vote turns left again after three
  // lefts, but approach needs five fresh lateral flags.
  for (int i = 0; i < 4; ++i) EXPECT_EQ(One(Pose::kLeft).state, MissionState::kOrient);
  EXPECT_EQ(One(Pose::kLeft).state, MissionState::kApproach);
}

TEST_F(PaperTest, ApproachLostToFrontFlipsScan) {
  ToApproach();
  for (int i = 0; i < 2; ++i) One(Pose::kFront);
  const ControlOutput o = One(Pose::kFront);
  EXPECT_EQ(o.state, MissionState::kOrient);
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, -kStep);
}

TEST_F(PaperTest, NoCandidateResetsAllButScanDirection) {
  One(Pose::kFront);  // scan -> -1
  const ControlOutput e = Empty();
  EXPECT_FLOAT_EQ(e.cmd.yaw_rate, kStep);  // always +0.15, whatever the scan
  EXPECT_EQ(static_cast<PaperController*>(c_.get())->scan_direction(), -1);
  // Scan kept at -1 and the vote forgot the old front: the next front
  // flips the scan to +1.
  EXPECT_FLOAT_EQ(One(Pose::kFront).cmd.yaw_rate, kStep);
  // Both histories are cleared: after four lefts and a gap one left is not
  // enough, and the vote holds only the new left.
  Make(Json::object());
  for (int i = 0; i < 4; ++i) One(Pose::kLeft);
  Empty();
  const ControlOutput o = One(Pose::kLeft);
  EXPECT_EQ(o.state, MissionState::kOrient);
  EXPECT_EQ(o.pose_smooth, Pose::kLeft);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(One(Pose::kLeft).state, MissionState::kOrient);
  EXPECT_EQ(One(Pose::kLeft).state, MissionState::kApproach);
}

TEST_F(PaperTest, NoCandidateDuringApproachReturnsToOrient) {
  ToApproach();
  One(Pose::kLeft);
  EXPECT_EQ(Empty().state, MissionState::kOrient);
  EXPECT_EQ(static_cast<PaperController*>(c_.get())->approach_steps(), 0);
  EXPECT_EQ(One(Pose::kLeft).state, MissionState::kOrient);
}

TEST_F(PaperTest, NoCandidateForgetsPreviousTarget) {
  c_->Step(Frame(1, {Det(BoxAt(500, 500, 100, 100), Pose::kLeft)}));
  c_->Step(Frame(2, {}));
  const ControlOutput o = c_->Step(Frame(3, {Det(BoxAt(2000, 900, 300, 300), Pose::kLeft),
                                             Det(BoxAt(500, 500, 100, 100), Pose::kLeft)}));
  EXPECT_FLOAT_EQ(o.target_box.cx(), 2000);
}

TEST_F(PaperTest, RatioThresholdCaptureStopsTheMission) {
  ToApproach();
  EXPECT_FALSE(One(Pose::kLeft, 215, 215).capture.has_value());  // 215 < 0.1 * 2160
  const ControlOutput o = One(Pose::kLeft, 300, 216);
  ASSERT_TRUE(o.capture.has_value());
  EXPECT_EQ(o.capture->reason, "ratio_threshold");
  EXPECT_EQ(o.state, MissionState::kCapture);
  EXPECT_FLOAT_EQ(o.capture->box.w(), 300);
  EXPECT_EQ(o.capture->frame_idx, idx_);
  EXPECT_EQ(o.capture->pose, Pose::kLeft);
  EXPECT_FLOAT_EQ(o.capture->conf, 0.9f);
  // The reference commands nothing on the frame it captures.
  EXPECT_FLOAT_EQ(o.cmd.forward, 0.f);
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, 0.f);
  EXPECT_TRUE(o.cmd.IsZero());
  EXPECT_TRUE(c_->Done());
  const ControlOutput after = One(Pose::kLeft, 400, 400);
  EXPECT_EQ(after.state, MissionState::kDone);
  EXPECT_FALSE(after.capture.has_value());
  EXPECT_TRUE(after.cmd.IsZero());
}

TEST_F(PaperTest, BoxesAreClippedToTheFrame) {
  ToApproach();
  // 300 x 250 px, but 90 px of it below the frame: 160 px high inside.
  ControlOutput o = c_->Step(Frame(++idx_, {Det(Box{1800, 2000, 2100, 2250}, Pose::kLeft)}));
  EXPECT_FALSE(o.capture.has_value());
  EXPECT_FLOAT_EQ(o.target_box.y2, 2160);
  o = c_->Step(Frame(++idx_, {Det(Box{1800, 1900, 2100, 2400}, Pose::kLeft)}));
  ASSERT_TRUE(o.capture.has_value());  // 260 px high inside
  EXPECT_FLOAT_EQ(o.capture->box.h(), 260);
}

TEST_F(PaperTest, RatioUsesTheSmallerFrameSide) {
  // 640x480 frame: threshold 48 px.
  for (int i = 0; i < 5; ++i)
    c_->Step(Frame(++idx_, {Det(BoxAt(320, 240, 50, 47), Pose::kLeft)}, 640, 480));
  ControlOutput o = c_->Step(Frame(++idx_, {Det(BoxAt(320, 240, 50, 47), Pose::kLeft)}, 640, 480));
  EXPECT_FALSE(o.capture.has_value());
  o = c_->Step(Frame(++idx_, {Det(BoxAt(320, 240, 50, 48), Pose::kLeft)}, 640, 480));
  ASSERT_TRUE(o.capture.has_value());
  EXPECT_EQ(o.capture->reason, "ratio_threshold");
}

TEST_F(PaperTest, Abs500CaptureWhenRatioIsOutOfReach) {
  // A 6000x6000 frame puts the ratio threshold at 600 px.
  auto step = [&](float w, float h) {
    return c_->Step(Frame(++idx_, {Det(BoxAt(3000, 3000, w, h), Pose::kRight)}, 6000, 6000));
  };
  for (int i = 0; i < 5; ++i) step(100, 100);
  EXPECT_FALSE(step(550, 499).capture.has_value());
  const ControlOutput o = step(550, 500);
  ASSERT_TRUE(o.capture.has_value());
  EXPECT_EQ(o.capture->reason, "abs_500x500");
}

TEST_F(PaperTest, TimeoutAfter300StepsKeepsTheBestBox) {
  ToApproach();
  int64_t best_frame = 0;
  for (int step = 1; step < 300; ++step) {
    // Boxes shrink and grow; the best min side is 150 at step 100.
    const float side = step == 100 ? 150.f : 100.f + (step % 7);
    const ControlOutput o = One(Pose::kLeft, side + 20, side);
    if (step == 100) best_frame = idx_;
    ASSERT_FALSE(o.capture.has_value()) << step;
  }
  const ControlOutput o = One(Pose::kLeft, 100, 90);
  ASSERT_TRUE(o.capture.has_value());
  EXPECT_EQ(o.capture->reason, "timeout_best_effort");
  EXPECT_FLOAT_EQ(o.capture->box.h(), 150);
  EXPECT_EQ(o.capture->frame_idx, best_frame);
  EXPECT_FLOAT_EQ(o.target_box.h(), 90);  // the log shows this frame's box
  EXPECT_TRUE(c_->Done());
}

TEST_F(PaperTest, BestBoxTieKeepsTheEarlier) {
  ToApproach();
  One(Pose::kLeft, 120, 110);
  const int64_t first = idx_;
  for (int i = 0; i < 298; ++i) One(Pose::kLeft, 130, 110);
  const ControlOutput o = One(Pose::kLeft, 100, 100);
  ASSERT_TRUE(o.capture.has_value());
  EXPECT_EQ(o.capture->frame_idx, first);
  EXPECT_FLOAT_EQ(o.capture->box.w(), 120);
}

TEST_F(PaperTest, BestBoxSurvivesReturnToOrient) {
  // FACTS: going back to ORIENT clears the side window and the approach
  // counter only; the best box is forgotten only by a full reset.
  ToApproach();
  One(Pose::kLeft, 200, 200);
  const int64_t best = idx_;
  for (int i = 0; i < 3; ++i) One(Pose::kFront);
  ASSERT_EQ(static_cast<PaperController*>(c_.get())->approach_steps(), 0);
  for (int i = 0; i < 5; ++i) One(Pose::kLeft);  // vote left after 3, approach after 5 flags
  ControlOutput o;
  for (int i = 0; i < 300 && !o.capture; ++i) o = One(Pose::kLeft);
  ASSERT_TRUE(o.capture.has_value());
  EXPECT_EQ(o.capture->reason, "timeout_best_effort");
  EXPECT_EQ(o.capture->frame_idx, best);
}

TEST_F(PaperTest, ScalesMultiplyCommands) {
  Make(ParseConfigText("mission: {paper: {yaw_scale: 2.0, forward_scale: 5.0}}", "t"));
  EXPECT_FLOAT_EQ(Empty().cmd.yaw_rate, 0.3f);
  EXPECT_FLOAT_EQ(One(Pose::kBackRight).cmd.yaw_rate, -0.3f);
  Make(ParseConfigText("mission: {paper: {yaw_scale: 2.0, forward_scale: 5.0}}", "t"));
  ToApproach();
  EXPECT_FLOAT_EQ(One(Pose::kLeft).cmd.forward, 0.5f);
}

TEST_F(PaperTest, LogFieldsDescribeTheTarget) {
  Detection d = Det(BoxAt(700, 400, 120, 60), Pose::kBackLeft, 0.77f, 3);
  d.track_id = 12;
  const ControlOutput o = c_->Step(Frame(1, {d}));
  EXPECT_TRUE(o.has_target);
  EXPECT_FLOAT_EQ(o.target_box.x1, 640);
  EXPECT_FLOAT_EQ(o.target_conf, 0.77f);
  EXPECT_EQ(o.target_cls, 3);
  EXPECT_EQ(o.target_track, 12);
  ASSERT_TRUE(o.pose_probs.has_value());
  EXPECT_FLOAT_EQ((*o.pose_probs)[static_cast<int>(Pose::kBackLeft)], 0.9f);
}

}  // namespace
}  // namespace doac
