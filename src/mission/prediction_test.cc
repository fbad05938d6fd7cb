// Controller::Predict: the decision of a tick between detections, on the
// tracker's boxes moved ahead to the tick.
#include <gtest/gtest.h>

#include "mission/controller.h"
#include "mission/test_util.h"

namespace doac {
namespace {

using testing::BoxAt;
using testing::Det;
using testing::Frame;

std::unique_ptr<Controller> Orbit(const std::string& yaml) {
  Json cfg = ParseConfigText(yaml, "t");
  ApplyOverride(&cfg, "mission.guard.enabled=false");
  ApplyOverride(&cfg, "mission.ego_motion=none");  // hand-made frames do not move with commands
  return MakeController("orbit", testing::WideLensConfig(cfg));
}

// An animal walking right at 3 px a frame (90 px/s).
FrameInput Walking(int64_t idx) {
  return Frame(idx, {Det(BoxAt(1000 + 3.0f * idx, 1000, 400, 250), Pose::kLeft)});
}

TEST(PredictTest, TargetBoxMovesAtTheTrackVelocity) {
  std::unique_ptr<Controller> c = Orbit("{}");
  EXPECT_FALSE(c->Predict(0.1, std::nullopt)) << "nothing to predict from before a frame";
  ControlOutput last;
  for (int64_t i = 1; i <= 60; ++i) last = c->Step(Walking(i));
  ASSERT_TRUE(last.has_target);
  const double t60 = Walking(60).t;
  const std::optional<ControlOutput> p = c->Predict(t60 + 0.5, std::nullopt);
  ASSERT_TRUE(p);
  ASSERT_TRUE(p->has_target);
  EXPECT_EQ(p->target_track, last.target_track);
  // Half a second at ~90 px/s.
  EXPECT_NEAR(p->target_box.cx() - last.target_box.cx(), 45, 3);
  EXPECT_NEAR(p->target_box.cy() - last.target_box.cy(), 0, 3);
  EXPECT_GT(p->target_bearing_rad, last.target_bearing_rad);  // further right
  // Predicting changed nothing: the next frame decides as if it had not run.
  std::unique_ptr<Controller> twin = Orbit("{}");
  for (int64_t i = 1; i <= 60; ++i) twin->Step(Walking(i));
  const ControlOutput a = c->Step(Walking(61)), b = twin->Step(Walking(61));
  EXPECT_EQ(a.target_box.cx(), b.target_box.cx());
  EXPECT_EQ(a.cmd.yaw_rate, b.cmd.yaw_rate);
  EXPECT_EQ(a.cmd.lateral, b.cmd.lateral);
  EXPECT_EQ(a.state, b.state);
}

TEST(PredictTest, NeverCapturesAndLeavesTheCaptureToTheFrame) {
  // Bursts of 3 frames at least 0.2 s apart: the second capture of the
  // burst waits for the clock, so a prediction can reach its time.
  const std::string yaml =
      "mission: {capture: {min_box_w_px: 200, min_box_h_px: 100},"
      " orbit: {flank_frames: 3, flank_frame_interval_s: 0.2, flank_burst_s: 10}}";
  const Detection a = Det(BoxAt(1920, 1080, 400, 250), Pose::kLeft);
  std::unique_ptr<Controller> ref = Orbit(yaml);
  std::vector<int64_t> fired;
  for (int64_t i = 1; i <= 60 && fired.size() < 2; ++i) {
    if (ref->Step(Frame(i, {a})).capture) fired.push_back(i);
  }
  ASSERT_EQ(fired.size(), 2u);
  const int64_t second = fired[1];
  std::unique_ptr<Controller> c = Orbit(yaml);
  for (int64_t i = 1; i < second; ++i) c->Step(Frame(i, {a}));
  // Every tick to the capturing frame's time and beyond: the decision is
  // the capture's (hold still) but no capture comes out of it.
  bool would_capture = false;
  for (double dt = 0; dt < 0.5; dt += 1.0 / 120) {
    const std::optional<ControlOutput> p = c->Predict(Frame(second - 1, {}).t + dt, std::nullopt);
    ASSERT_TRUE(p);
    EXPECT_FALSE(p->capture) << dt;
    if (p->state == MissionState::kCapture) would_capture = true;
  }
  EXPECT_TRUE(would_capture);
  // The perceived frame still captures, and only it.
  const ControlOutput o = c->Step(Frame(second, {a}));
  ASSERT_TRUE(o.capture);
  EXPECT_EQ(o.capture->frame_idx, second);
}

TEST(PredictTest, ThePaperProfileHoldsItsCommand) {
  std::unique_ptr<Controller> c = MakeController("paper", Json::object());
  c->Step(Frame(1, {Det(BoxAt(1000, 1000, 400, 250), Pose::kLeft)}));
  EXPECT_FALSE(c->Predict(1.0, std::nullopt));
}

TEST(PredictTest, TrackBaselinePredictsToo) {
  std::unique_ptr<Controller> c = MakeController("track", Json::object());
  EXPECT_FALSE(c->Predict(0.1, std::nullopt));
  for (int64_t i = 1; i <= 10; ++i) c->Step(Walking(i));
  const std::optional<ControlOutput> p = c->Predict(Walking(10).t + 0.2, std::nullopt);
  ASSERT_TRUE(p);
  EXPECT_FALSE(p->capture);
}

}  // namespace
}  // namespace doac
