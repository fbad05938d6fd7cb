#include "mission/orbit_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "mission/range_estimate.h"
#include "mission/test_util.h"

namespace doac {
namespace {

using testing::BoxAt;
using testing::Det;
using testing::Frame;

// A small closed loop: one standing animal on flat ground seen by a
// pinhole camera on a drone flying body-frame velocity commands. Angles are
// compass style (clockwise from north), positions (north, east) in metres.
struct MiniWorld {
  double animal_heading = 0;  // where its head points
  double n = 30, e = 0;       // drone position (animal at the origin)
  double heading = M_PI;      // drone (and camera) heading
  double focal = FrameFocalPx(CameraConfig(), 3840);
  // Imperfect perception: the classifier is right with this probability
  // (else off by one pose, either way) and a frame misses the animal with
  // `miss` probability.
  double accuracy = 1.0, miss = 0.0;
  mutable std::mt19937 rng{7};
  mutable int wrong = 0;  // frames the classifier got wrong

  double Range() const { return std::hypot(n, e); }
  // The pose the camera sees: from the animal, the drone's bearing relative
  // to the animal's nose; 0 = front, -90 deg = left flank (core/types.h
  // order goes -45 deg per index).
  Pose Seen() const {
    const double beta = std::atan2(e, n) - animal_heading;
    const int k = static_cast<int>(std::lround(-beta / (M_PI / 4)));
    return static_cast<Pose>(((k % 8) + 8) % 8);
  }
  std::optional<Detection> Detect() const {
    const double to_animal = std::atan2(-e, -n);
    const double err = std::remainder(to_animal - heading, 2 * M_PI);
    if (std::abs(err) > 0.5) return std::nullopt;
    std::uniform_real_distribution<double> u(0, 1);
    if (u(rng) < miss) return std::nullopt;
    Pose seen = Seen();
    if (u(rng) >= accuracy) {
      seen = static_cast<Pose>((static_cast<int>(seen) + (u(rng) < 0.5 ? 1 : 7)) % 8);
      ++wrong;
    }
    const double beta = std::atan2(e, n) - animal_heading;
    const double d = Range();
    const double w = focal * (2.5 * std::abs(std::sin(beta)) + 0.6 * std::abs(std::cos(beta))) / d;
    const double h = focal * 1.4 / d;
    return Det(BoxAt(static_cast<float>(1920 + focal * std::tan(err)), 1080, static_cast<float>(w),
                     static_cast<float>(h)),
               seen, 0.9f);
  }
  void Fly(const Command& c, double dt) {
    n += dt * (c.forward * std::cos(heading) - c.lateral * std::sin(heading));
    e += dt * (c.forward * std::sin(heading) + c.lateral * std::cos(heading));
    heading += dt * c.yaw_rate;
  }
};

struct FlightResult {
  std::optional<CaptureDecision> capture;
  double min_range = 1e9;
  double max_speed = 0, max_yaw = 0;
  int first_lateral_sign = 0;  // sign of the first nonzero lateral command
  Pose pose_at_capture = Pose::kFront;
  int hold_frames = 0;  // the guard must not mistake the drone's motion for fleeing
  int frames = 0;
  int wrong_poses = 0;  // frames whose reported pose was not the true one
};

FlightResult FlyMission(MiniWorld w, const Json& cfg, double seconds = 120) {
  auto c = MakeController("orbit", testing::WideLensConfig(cfg));
  FlightResult r;
  const double dt = 0.1;
  for (int i = 0; i * dt < seconds && !r.capture; ++i) {
    FrameInput f = Frame(i + 1, {}, 3840, 2160);
    f.t = i * dt;
    if (auto d = w.Detect()) f.detections.push_back(*d);
    const ControlOutput o = c->Step(f);
    if (o.state == MissionState::kHold) ++r.hold_frames;
    if (o.capture) {
      r.capture = o.capture;
      r.pose_at_capture = w.Seen();
    }
    if (r.first_lateral_sign == 0 && o.cmd.lateral != 0)
      r.first_lateral_sign = o.cmd.lateral > 0 ? 1 : -1;
    r.max_speed = std::max(r.max_speed, std::hypot<double>(o.cmd.forward, o.cmd.lateral));
    r.max_yaw = std::max(r.max_yaw, std::abs<double>(o.cmd.yaw_rate));
    w.Fly(o.cmd, dt);
    r.min_range = std::min(r.min_range, w.Range());
    ++r.frames;
  }
  r.wrong_poses = w.wrong;
  return r;
}

// Starting 30 m north of an animal that shows `start`, the orbit profile
// must circle the right way, end up at a lateral flank, close in without
// passing the standoff or the speed limits, and capture a 500x500 box.
void ExpectCaptureFrom(Pose start, int expected_dir) {
  MiniWorld w;
  // Seen() = start  <=>  animal_heading = k * 45 deg (drone due north).
  w.animal_heading = static_cast<int>(start) * M_PI / 4;
  ASSERT_EQ(w.Seen(), start);
  const FlightResult r = FlyMission(w, Json::object());
  ASSERT_TRUE(r.capture.has_value()) << PoseName(start);
  EXPECT_EQ(r.first_lateral_sign, expected_dir) << PoseName(start);
  EXPECT_TRUE(IsLateral(r.pose_at_capture)) << PoseName(start);
  EXPECT_GE(r.capture->box.min_side(), 500);
  EXPECT_GE(r.min_range, 7.0 * 0.95) << "standoff violated, " << PoseName(start);
  EXPECT_LE(r.max_speed, 3.0 + 1e-4);
  EXPECT_LE(r.max_yaw, 0.5 + 1e-4);
  EXPECT_EQ(r.hold_frames, 0) << PoseName(start);
}

TEST(OrbitClosedLoopTest, FrontLeftOrbitsRight) { ExpectCaptureFrom(Pose::kFrontLeft, 1); }
TEST(OrbitClosedLoopTest, BackLeftOrbitsLeft) { ExpectCaptureFrom(Pose::kBackLeft, -1); }
TEST(OrbitClosedLoopTest, FrontRightOrbitsLeft) { ExpectCaptureFrom(Pose::kFrontRight, -1); }
TEST(OrbitClosedLoopTest, BackRightOrbitsRight) { ExpectCaptureFrom(Pose::kBackRight, 1); }
TEST(OrbitClosedLoopTest, FrontKeepsDefaultDirection) { ExpectCaptureFrom(Pose::kFront, 1); }

TEST(OrbitClosedLoopTest, SurvivesAPaperGradeClassifier) {
  // 75 % accuracy (the paper's held-out figure) and 10 % missed frames.
  for (Pose start : {Pose::kFrontLeft, Pose::kBackRight, Pose::kBack}) {
    MiniWorld w;
    w.animal_heading = static_cast<int>(start) * M_PI / 4;
    w.accuracy = 0.75;
    w.miss = 0.1;
    const FlightResult r = FlyMission(w, Json::object());
    ASSERT_TRUE(r.capture.has_value()) << PoseName(start);
    EXPECT_TRUE(IsLateral(r.pose_at_capture)) << PoseName(start);
    EXPECT_GE(r.min_range, 7.0 * 0.95);
    // The controller really saw the errors: about a quarter of the frames
    // with a detection reported a neighbouring pose.
    EXPECT_GT(r.wrong_poses, r.frames / 10) << PoseName(start);
  }
}

TEST(OrbitClosedLoopTest, LargerStandoffIsNeverCrossed) {
  MiniWorld w;
  w.animal_heading = -M_PI / 2;  // lateral from the start
  const FlightResult r =
      FlyMission(w,
                 ParseConfigText("mission: {orbit: {standoff_m: 12, orbit_radius_m: 15,"
                                 " target_timeout_s: 40}}",
                                 "t"),
                 60);
  EXPECT_GE(r.min_range, 12 * 0.97);
  // At 12 m a zebra's box is 325 px high: no 500x500 capture, so after the
  // timeout it keeps a best-effort picture of the flank.
  ASSERT_TRUE(r.capture.has_value());
  EXPECT_EQ(r.capture->reason, "timeout_best_effort");
}

// Open-loop tests with hand-made frames.
class OrbitTest : public ::testing::Test {
 protected:
  // Hand-made frames do not move as the commands would move the camera, so
  // the guard (which removes the drone's own motion) stays off unless a
  // test is about it.
  void Make(const std::string& yaml = "{}") {
    Json cfg = ParseConfigText(yaml, "t");
    if (yaml.find("guard") == std::string::npos) ApplyOverride(&cfg, "mission.guard.enabled=false");
    c_ = MakeController("orbit", testing::WideLensConfig(cfg));
  }
  ControlOutput Step(std::vector<Detection> dets) {
    FrameInput f = Frame(++idx_, std::move(dets));
    return c_->Step(f);
  }
  OrbitController* orbit() { return static_cast<OrbitController*>(c_.get()); }
  std::unique_ptr<Controller> c_;
  int64_t idx_ = 0;
};

TEST_F(OrbitTest, SearchesWhenNothingIsTracked) {
  Make("mission: {orbit: {search_yaw_rate_rps: 0.25}}");
  const ControlOutput o = Step({});
  EXPECT_EQ(o.state, MissionState::kSearch);
  EXPECT_FLOAT_EQ(o.cmd.yaw_rate, 0.25f);
  EXPECT_FALSE(o.has_target);
  EXPECT_EQ(c_->Name(), "orbit");
}

TEST_F(OrbitTest, CapturesEachAnimalOnceThenMovesOn) {
  // One picture of any surface per animal (no flanks, one-frame bursts).
  Make(
      "mission: {capture: {min_box_w_px: 200, min_box_h_px: 100}, orbit: {flank_frames: 1}}\n"
      "species: {zebra: {flanks: []}}");
  const Detection a = Det(BoxAt(1000, 1000, 400, 250), Pose::kLeft);
  const Detection b = Det(BoxAt(2800, 1000, 300, 200), Pose::kRight);
  std::vector<int> captured;
  int not_target = 0;
  for (int i = 0; i < 10; ++i) {
    const ControlOutput o = Step({a, b});
    if (o.capture) {
      captured.push_back(o.capture->track_id);
      EXPECT_EQ(o.state, MissionState::kCapture);
      EXPECT_TRUE(o.cmd.IsZero());
      EXPECT_EQ(o.capture->frame_idx, idx_);
    }
    // The other animal qualifies too: captured on the same frame, not the target.
    for (const CaptureDecision& d : o.also_captured) {
      captured.push_back(d.track_id);
      EXPECT_FALSE(d.target);
      ++not_target;
    }
  }
  ASSERT_EQ(captured.size(), 2u);
  EXPECT_EQ(not_target, 1);
  EXPECT_NE(captured[0], captured[1]);
  EXPECT_EQ(orbit()->captures(), 2);
  EXPECT_FALSE(c_->Done());
  EXPECT_EQ(Step({a, b}).state, MissionState::kSearch);  // everyone done
}

TEST_F(OrbitTest, BurstTakesSpacedFramesOfOneFlankThenGoesForTheOther) {
  // 30 fps frames; bursts of 3 frames at least 0.2 s apart.
  Make(
      "mission: {capture: {min_box_w_px: 200, min_box_h_px: 100},"
      " orbit: {flank_frames: 3, flank_frame_interval_s: 0.2, flank_burst_s: 10}}");
  const Detection a = Det(BoxAt(1920, 1080, 400, 250), Pose::kLeft);
  std::vector<double> times;
  ControlOutput o;
  for (int i = 0; i < 60; ++i) {
    o = Step({a});
    if (o.capture) {
      times.push_back((idx_ - 1) / 30.0);
      EXPECT_EQ(o.capture->pose, Pose::kLeft);
    }
  }
  ASSERT_EQ(times.size(), 3u);
  for (size_t i = 1; i < times.size(); ++i) EXPECT_GE(times[i] - times[i - 1], 0.2 - 1e-9);
  // The left flank is collected; the right one is missing, so the drone
  // stays on the same animal and circles (left to right: either way round).
  const int id = orbit()->target_id();
  EXPECT_GT(id, 0);
  EXPECT_EQ(orbit()->goals().Collected(id), std::vector<Pose>{Pose::kLeft});
  EXPECT_EQ(o.state, MissionState::kOrient);
  EXPECT_NE(o.cmd.lateral, 0.f);
  // Seeing the right flank now completes the animal.
  const Detection right = Det(BoxAt(1920, 1080, 400, 250), Pose::kRight);
  int more = 0;
  for (int i = 0; i < 90; ++i) {
    o = Step({right});
    if (o.capture) {
      ++more;
      EXPECT_EQ(o.capture->track_id, id);
      EXPECT_EQ(o.capture->pose, Pose::kRight);
    }
  }
  EXPECT_EQ(more, 3);
  EXPECT_EQ(orbit()->target_id(), -1);
  EXPECT_EQ(o.state, MissionState::kSearch);
}

TEST_F(OrbitTest, BurstEndsOnTimeWithFewerFrames) {
  Make(
      "mission: {capture: {min_box_w_px: 200, min_box_h_px: 100},"
      " orbit: {flank_frames: 5, flank_frame_interval_s: 0.1, flank_burst_s: 0.5}}\n"
      "species: {zebra: {flanks: [left]}}");
  const Detection a = Det(BoxAt(1920, 1080, 400, 250), Pose::kLeft);
  const Detection turned = Det(BoxAt(1920, 1080, 400, 250), Pose::kFrontLeft);
  int n = 0;
  for (int i = 0; i < 90; ++i) {
    // The left flank shows for only the first frames after the gate opens.
    const ControlOutput o = Step({i < 12 ? a : turned});
    if (o.capture) ++n;
  }
  EXPECT_GE(n, 1);
  EXPECT_LT(n, 5);
  EXPECT_EQ(orbit()->target_id(), -1);  // the only flank wanted is collected
}

TEST_F(OrbitTest, OneSideOnlyWantsThatSide) {
  Make(
      "mission: {capture: {min_box_w_px: 200, min_box_h_px: 100}, orbit: {flank_frames: 1}}\n"
      "species: {zebra: {flanks: [right]}}");
  // The left flank qualifies by size and pose but is not a goal.
  for (int i = 0; i < 20; ++i) {
    const ControlOutput o = Step({Det(BoxAt(1920, 1080, 400, 250), Pose::kLeft)});
    EXPECT_FALSE(o.capture.has_value());
  }
  bool got = false;
  for (int i = 0; i < 90 && !got; ++i) {
    got = Step({Det(BoxAt(1920, 1080, 400, 250), Pose::kRight)}).capture.has_value();
  }
  EXPECT_TRUE(got);
}

TEST_F(OrbitTest, BoxCutByTheFrameEdgeIsNotCapturedAndClimbs) {
  Make("mission: {capture: {min_box_w_px: 200, min_box_h_px: 200}}");
  // A tall animal whose head touches the top edge of a pitched-down camera.
  const Detection cut = Det(Box{1700, 0, 2100, 900}, Pose::kLeft);
  ControlOutput o;
  for (int i = 0; i < 20; ++i) {
    FrameInput f = Frame(++idx_, {cut});
    Telemetry tel;
    tel.alt_rel_m = 15;
    f.telemetry = tel;
    o = c_->Step(f);
    EXPECT_FALSE(o.capture.has_value());
  }
  EXPECT_LT(o.cmd.vertical, 0.f);  // -down: climb, so the animal moves down the image
  // The same box clear of the edge is captured.
  bool got = false;
  for (int i = 0; i < 5 && !got; ++i) {
    got = Step({Det(Box{1700, 300, 2100, 1200}, Pose::kLeft)}).capture.has_value();
  }
  EXPECT_TRUE(got);
}

TEST(OrbitClosedLoopTest, CollectsBothFlanksOfOneAnimal) {
  MiniWorld w;
  w.animal_heading = -M_PI / 2;  // left flank toward the drone at the start
  auto c = MakeController("orbit", testing::WideLensConfig(ParseConfigText(
                                       "mission: {orbit: {flank_frames: 2}}", "t")));
  std::vector<CaptureDecision> caps;
  std::vector<Pose> seen;
  double min_range = 1e9;
  const double dt = 0.1;
  for (int i = 0; i * dt < 240; ++i) {
    FrameInput f = Frame(i + 1, {}, 3840, 2160);
    f.t = i * dt;
    if (auto d = w.Detect()) f.detections.push_back(*d);
    const ControlOutput o = c->Step(f);
    if (o.capture) {
      caps.push_back(*o.capture);
      seen.push_back(w.Seen());
    }
    w.Fly(o.cmd, dt);
    min_range = std::min(min_range, w.Range());
  }
  // The first flank in a burst of two, then the other one of the same
  // individual. (Once done, the drone searches on and later finds the same
  // animal again as a new track: the tracker cannot know it is the same.)
  ASSERT_GE(caps.size(), 4u);
  EXPECT_TRUE(IsLateral(seen[0]));
  EXPECT_EQ(seen[1], seen[0]);
  EXPECT_EQ(seen[2], MirrorPose(seen[0]));
  EXPECT_EQ(seen[3], seen[2]);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(caps[i].track_id, caps[0].track_id);
    EXPECT_EQ(caps[i].pose, seen[i]);
  }
  if (caps.size() > 4) {
    EXPECT_NE(caps[4].track_id, caps[0].track_id);
  }
  EXPECT_GE(min_range, 7.0 * 0.95);
}

TEST_F(OrbitTest, LargestAnimalFirstAndMaxCapturesStops) {
  Make("mission: {capture: {min_box_w_px: 200, min_box_h_px: 100}, orbit: {max_captures: 1}}");
  const Detection a = Det(BoxAt(1000, 1000, 400, 250), Pose::kLeft);
  const Detection b = Det(BoxAt(2800, 1000, 300, 200), Pose::kRight);
  std::optional<CaptureDecision> cap;
  for (int i = 0; i < 10 && !cap; ++i) cap = Step({b, a}).capture;
  ASSERT_TRUE(cap.has_value());
  EXPECT_FLOAT_EQ(cap->box.w(), 400);
  EXPECT_TRUE(c_->Done());
  EXPECT_EQ(Step({a, b}).state, MissionState::kDone);
}

TEST_F(OrbitTest, NoCaptureWithoutTheSurfaceOrSize) {
  Make();
  // Huge but frontal: orients, never captures.
  for (int i = 0; i < 20; ++i) {
    const ControlOutput o = Step({Det(BoxAt(1920, 1080, 700, 700), Pose::kFront)});
    EXPECT_FALSE(o.capture.has_value());
    if (i > 5) {
      EXPECT_EQ(o.state, MissionState::kOrient);
    }
  }
  Make();
  // Lateral but small: approaches, never captures.
  for (int i = 0; i < 20; ++i) {
    const ControlOutput o = Step({Det(BoxAt(1920, 1080, 300, 160), Pose::kLeft)});
    EXPECT_FALSE(o.capture.has_value());
    if (i > 5) {
      EXPECT_EQ(o.state, MissionState::kApproach);
      EXPECT_GT(o.cmd.forward, 0);
    }
  }
}

TEST_F(OrbitTest, RawPoseMustAgreeAtCapture) {
  Make("mission: {capture: {min_box_w_px: 400, min_box_h_px: 250}, pose: {decay_s: 100}}");
  for (int i = 0; i < 5; ++i) Step({Det(BoxAt(1920, 1080, 390, 240), Pose::kLeft)});
  // Now big enough, but this frame's classifier says front-left.
  const ControlOutput o = Step({Det(BoxAt(1920, 1080, 400, 250), Pose::kFrontLeft)});
  EXPECT_FALSE(o.capture.has_value());
  EXPECT_TRUE(Step({Det(BoxAt(1920, 1080, 400, 250), Pose::kLeft)}).capture.has_value());
}

TEST_F(OrbitTest, OrbitCommandsKeepTheTargetCentred) {
  Make();
  ControlOutput o;
  for (int i = 0; i < 6; ++i) o = Step({Det(BoxAt(1920, 1080, 150, 120), Pose::kFrontLeft)});
  EXPECT_EQ(o.state, MissionState::kOrient);
  EXPECT_FLOAT_EQ(o.cmd.lateral, 1.5f);  // orbit right
  EXPECT_LT(o.cmd.yaw_rate, 0);          // turning left keeps the animal ahead
  EXPECT_NEAR(o.cmd.yaw_rate, -1.5 / o.target_range_m, 1e-3);
  EXPECT_EQ(orbit()->orbit_direction(), 1);
  // Off-centre to the right: yaw feedback adds a clockwise turn.
  Make();
  for (int i = 0; i < 6; ++i) o = Step({Det(BoxAt(2600, 1080, 150, 120), Pose::kBackLeft)});
  EXPECT_FLOAT_EQ(o.cmd.lateral, -1.5f);
  EXPECT_GT(o.cmd.yaw_rate, 1.5 / o.target_range_m);
}

TEST_F(OrbitTest, ApproachSlowsNearTheGoal) {
  Make("mission: {orbit: {standoff_m: 1, orbit_radius_m: 2}}");
  auto forward_at = [&](float h) {
    Make("mission: {orbit: {standoff_m: 1, orbit_radius_m: 2}}");
    ControlOutput o;
    for (int i = 0; i < 6; ++i) o = Step({Det(BoxAt(1920, 1080, 1.8f * h, h), Pose::kRight)});
    EXPECT_EQ(o.state, MissionState::kApproach);
    return o.cmd.forward;
  };
  const float far = forward_at(100), mid = forward_at(400), near = forward_at(495);
  EXPECT_FLOAT_EQ(far, 2.0f);
  EXPECT_LT(mid, far);
  EXPECT_GT(mid, near);
  EXPECT_FLOAT_EQ(near, 0.3f);
}

TEST_F(OrbitTest, StandoffBacksOffWhenTooClose) {
  // Box of a lateral zebra at 5 m, inside the 7 m standoff, capture out of reach.
  const double f = FrameFocalPx(CameraConfig(), 3840);
  Make("mission: {capture: {min_box_w_px: 3000, min_box_h_px: 3000}}");
  ControlOutput o;
  for (int i = 0; i < 6; ++i) {
    o = Step({Det(BoxAt(1920, 1080, f * 2.5 / 5, f * 1.4 / 5), Pose::kLeft)});
  }
  EXPECT_EQ(o.state, MissionState::kApproach);
  EXPECT_NEAR(o.target_range_m, 5, 0.01);
  EXPECT_FLOAT_EQ(o.cmd.forward, -1.0f);  // min(max_backoff, 0.5 * 2 m)
  // Just outside: brakes to the standoff gain.
  Make("mission: {capture: {min_box_w_px: 3000, min_box_h_px: 3000}}");
  for (int i = 0; i < 6; ++i) {
    o = Step({Det(BoxAt(1920, 1080, f * 2.5 / 7.5, f * 1.4 / 7.5), Pose::kLeft)});
  }
  EXPECT_NEAR(o.cmd.forward, 0.25f, 1e-3);
  EXPECT_EQ(o.note, "approach: at standoff");
}

TEST_F(OrbitTest, ApproachDescendsWithTelemetry) {
  Make("mission: {orbit: {approach_alt_m: 10, max_vertical_mps: 0.8}}");
  ControlOutput o;
  for (int i = 0; i < 6; ++i) {
    FrameInput f = Frame(++idx_, {Det(BoxAt(1920, 1080, 300, 170), Pose::kLeft)});
    Telemetry tel;
    tel.alt_rel_m = i < 5 ? 30 : 10.5;
    f.telemetry = tel;
    o = c_->Step(f);
    if (i == 4) {
      EXPECT_EQ(o.state, MissionState::kApproach);
      EXPECT_FLOAT_EQ(o.cmd.vertical, 0.8f);  // clamped descent
    }
  }
  EXPECT_FLOAT_EQ(o.cmd.vertical, 0.25f);  // 0.5 m/s per m above 10 m
  // No telemetry, no vertical motion.
  EXPECT_FLOAT_EQ(Step({Det(BoxAt(1920, 1080, 300, 170), Pose::kLeft)}).cmd.vertical, 0.f);
}

TEST_F(OrbitTest, TimeoutMarksTheAnimalDoneAndPicksTheNext) {
  Make("mission: {orbit: {target_timeout_s: 1}}");
  const Detection big = Det(BoxAt(1000, 1000, 300, 300), Pose::kFront);
  const Detection small = Det(BoxAt(3000, 1000, 100, 100), Pose::kFront);
  int first = -1, second = -1;
  for (int i = 0; i < 60; ++i) {
    Step({big, small});
    if (i == 5) first = orbit()->target_id();
    if (i == 50) second = orbit()->target_id();
  }
  EXPECT_GT(first, 0);
  EXPECT_GT(second, 0);
  EXPECT_NE(first, second);
}

TEST_F(OrbitTest, GuardHoldsWhileTheTargetFlees) {
  // Centred, so approaching needs no turning and the camera's own motion
  // moves the animal's image hardly at all.
  Make("mission: {guard: {calm_s: 1}}");
  ControlOutput o;
  for (int i = 0; i < 10; ++i) o = Step({Det(BoxAt(1920, 900, 200, 120), Pose::kLeft)});
  ASSERT_EQ(o.state, MissionState::kApproach);
  // Running down the image at 3 body lengths per second (600 px/s).
  float y = 900;
  bool held = false;
  for (int i = 0; i < 20; ++i) {
    y += 600.f / 30;
    o = Step({Det(BoxAt(1920, y, 200, 120), Pose::kLeft)});
    if (o.state == MissionState::kHold) {
      held = true;
      EXPECT_TRUE(o.cmd.IsZero());
      EXPECT_NE(o.note.find("guard"), std::string::npos);
    }
  }
  EXPECT_TRUE(held);
  // Stops; holds through the calm second, then approaches again.
  int hold_frames = 0;
  for (int i = 0; i < 60; ++i) {
    o = Step({Det(BoxAt(1920, y, 200, 120), Pose::kLeft)});
    if (o.state == MissionState::kHold) ++hold_frames;
  }
  EXPECT_GE(hold_frames, 25);
  EXPECT_EQ(o.state, MissionState::kApproach);
}

TEST_F(OrbitTest, GuardCanBackOff) {
  Make("mission: {guard: {action: back_off, backoff_mps: 0.7}}");
  for (int i = 0; i < 10; ++i) Step({Det(BoxAt(1920, 900, 200, 120), Pose::kLeft)});
  float y = 900;
  ControlOutput o;
  for (int i = 0; i < 10 && o.state != MissionState::kHold; ++i) {
    y += 20;
    o = Step({Det(BoxAt(1920, y, 200, 120), Pose::kLeft)});
  }
  ASSERT_EQ(o.state, MissionState::kHold);
  EXPECT_FLOAT_EQ(o.cmd.forward, -0.7f);
}

TEST_F(OrbitTest, EgoMotionNoneForRecordedVideo) {
  // Recorded video does not turn when the controller says so: with the
  // default ("commands") the tracker expects the animal to slide across the
  // image and the guard reads the standing animal as running; with "none"
  // it stays calm and keeps one id.
  const Detection off = Det(BoxAt(3000, 1000, 200, 120), Pose::kFront);
  auto run = [&](const std::string& ego) {
    c_ = MakeController("orbit", ParseConfigText("mission: {ego_motion: " + ego + "}", "t"));
    int holds = 0;
    for (int i = 0; i < 60; ++i) holds += Step({off}).state == MissionState::kHold;
    return holds;
  };
  EXPECT_GT(run("commands"), 0);
  EXPECT_EQ(run("none"), 0);
  EXPECT_EQ(orbit()->target_id(), 1);
  EXPECT_THROW(MakeController("orbit", ParseConfigText("mission: {ego_motion: magic}", "t")),
               Error);
}

TEST_F(OrbitTest, EgoMotionFromTelemetryHeadings) {
  // The vehicle turns at 0.2 rad/s on its own (a pilot); the telemetry
  // headings say so and the image slides accordingly: not a fleeing animal.
  const double f = FrameFocalPx(CameraConfig(), 3840);
  auto run = [&](const std::string& ego) {
    c_ = MakeController("orbit", ParseConfigText("mission: {ego_motion: " + ego + "}", "t"));
    int holds = 0;
    for (int i = 0; i < 60; ++i) {
      FrameInput fr = Frame(
          ++idx_,
          {Det(BoxAt(static_cast<float>(3000 - f * 0.2 * i / 30), 1000, 200, 120), Pose::kFront)});
      fr.t = i / 30.0;
      Telemetry tel;
      tel.has_local = true;
      tel.yaw_rad = 0.2 * i / 30;
      tel.gimbal_pitch_deg = 0;  // the image slides as a level camera's does
      fr.telemetry = tel;
      holds += c_->Step(fr).state == MissionState::kHold;
    }
    return holds;
  };
  EXPECT_EQ(run("telemetry"), 0);
  EXPECT_GT(run("none"), 0);
}

TEST_F(OrbitTest, LostTargetWaitsThenGivesUp) {
  Make("mission: {orbit: {lost_timeout_s: 0.5}}");
  for (int i = 0; i < 6; ++i) Step({Det(BoxAt(1000, 1000, 200, 120), Pose::kFront)});
  const int id = orbit()->target_id();
  ASSERT_GT(id, 0);
  ControlOutput o = Step({});
  EXPECT_EQ(o.note, "target lost: waiting");
  EXPECT_EQ(orbit()->target_id(), id);
  EXPECT_FLOAT_EQ(o.cmd.forward, 0);
  EXPECT_FLOAT_EQ(o.cmd.lateral, 0);
  for (int i = 0; i < 20; ++i) o = Step({});
  EXPECT_EQ(orbit()->target_id(), -1);
  EXPECT_EQ(o.state, MissionState::kSearch);
}

}  // namespace
}  // namespace doac
