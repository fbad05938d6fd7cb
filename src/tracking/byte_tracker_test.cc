#include "tracking/byte_tracker.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "tracking/assignment.h"
#include "tracking/target_select.h"

namespace doac {
namespace {

constexpr double kDt = 1.0 / 30;

Detection D(float cx, float cy, float w = 80, float h = 60, float conf = 0.9f) {
  Detection d;
  d.box = Box{cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2};
  d.conf = conf;
  return d;
}

TEST(KalmanBoxTest, LearnsVelocityInPixelsPerSecond) {
  KalmanBox k(D(100, 200).box);
  for (int i = 1; i <= 60; ++i) {
    k.Predict(kDt);
    k.Update(D(100 + 3.0f * i, 200).box);  // 3 px/frame = 90 px/s
  }
  EXPECT_NEAR(k.vx(), 90.0, 3.0);
  EXPECT_NEAR(k.vy(), 0.0, 3.0);
  k.Predict(1.0);  // one second ahead
  EXPECT_NEAR(k.box().cx(), 100 + 180 + 90, 5.0);
}

TEST(GreedyIoUMatchTest, TakesBestPairsFirst) {
  const std::vector<Box> rows = {D(100, 100).box, D(130, 100).box};
  const std::vector<Box> cols = {D(125, 100).box, D(500, 500).box, D(105, 100).box};
  const auto m = GreedyIoUMatch(rows, cols, 0.2f);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], std::make_pair(0, 2));  // IoU of 5 px shift is the best
  EXPECT_EQ(m[1], std::make_pair(1, 0));
  EXPECT_TRUE(GreedyIoUMatch(rows, {D(900, 900).box}, 0.2f).empty());
}

TEST(ByteTrackerTest, ConfirmsAfterMinHitsAndDropsGhosts) {
  ByteTracker tr;
  auto out = tr.Update({D(100, 100)}, 0);
  EXPECT_EQ(out[0].track_id, -1);  // tentative
  out = tr.Update({D(102, 100), D(900, 500)}, kDt);
  EXPECT_EQ(out[0].track_id, 1);
  EXPECT_EQ(out[1].track_id, -1);
  // The one-frame ghost at (900, 500) vanishes: removed, not lost.
  tr.Update({D(104, 100)}, 2 * kDt);
  EXPECT_EQ(tr.tracks().size(), 1u);
}

TEST(ByteTrackerTest, IdSurvivesMissedFrames) {
  TrackerConfig cfg;
  cfg.max_age = 30;
  ByteTracker tr(cfg);
  double t = 0;
  int id = -1;
  float x = 100;
  for (int i = 0; i < 20; ++i, t += kDt, x += 4) id = tr.Update({D(x, 300)}, t)[0].track_id;
  ASSERT_GT(id, 0);
  // Hidden for 15 frames while it keeps walking 4 px/frame.
  for (int i = 0; i < 15; ++i, t += kDt, x += 4) {
    tr.Update({}, t);
    ASSERT_NE(tr.Find(id), nullptr);
    EXPECT_EQ(tr.Find(id)->state, TrackState::kLost);
  }
  // The coasting prediction meets it where it reappears, 60 px further on.
  const auto out = tr.Update({D(x, 300)}, t);
  EXPECT_EQ(out[0].track_id, id);
  EXPECT_EQ(tr.Find(id)->state, TrackState::kTracked);
}

TEST(ByteTrackerTest, LostTrackRemovedAfterMaxAge) {
  TrackerConfig cfg;
  cfg.max_age = 5;
  ByteTracker tr(cfg);
  tr.Update({D(100, 100)}, 0);
  tr.Update({D(100, 100)}, kDt);
  for (int i = 0; i < 5; ++i) tr.Update({}, (2 + i) * kDt);
  EXPECT_NE(tr.Find(1), nullptr);
  tr.Update({}, 8 * kDt);
  EXPECT_EQ(tr.Find(1), nullptr);
  // A new animal in the same place gets a fresh id.
  tr.Update({D(100, 100)}, 9 * kDt);
  EXPECT_EQ(tr.Update({D(100, 100)}, 10 * kDt)[0].track_id, 2);
}

TEST(ByteTrackerTest, WeakDetectionsKeepTracksButStartNone) {
  ByteTracker tr;
  tr.Update({D(100, 100)}, 0);
  tr.Update({D(100, 100)}, kDt);
  // Half hidden in grass: confidence 0.3 is below high_conf but matched.
  auto out = tr.Update({D(101, 100, 80, 60, 0.3f), D(700, 700, 80, 60, 0.3f)}, 2 * kDt);
  EXPECT_EQ(out[0].track_id, 1);
  EXPECT_EQ(out[1].track_id, -1);
  EXPECT_EQ(tr.tracks().size(), 1u);
  // Below low_conf it is noise: the track misses.
  tr.Update({D(101, 100, 80, 60, 0.05f)}, 3 * kDt);
  EXPECT_EQ(tr.Find(1)->state, TrackState::kLost);
}

TEST(ByteTrackerTest, CrossingAnimalsKeepTheirIds) {
  ByteTracker tr;
  double t = 0;
  int a = -1, b = -1;
  // A walks right, B walks left along nearly the same line; they pass
  // through each other around frame 50, and B is hidden behind A for 12
  // frames while they overlap: B reappears 72 px from where it vanished,
  // too far for plain IoU, so only the Kalman prediction keeps its id.
  for (int i = 0; i <= 100; ++i, t += kDt) {
    const float xa = 300 + 6.0f * i, xb = 900 - 6.0f * i;
    std::vector<Detection> dets = {D(xa, 400)};
    const bool hidden = i >= 45 && i < 57;
    if (!hidden) dets.push_back(D(xb, 410));
    const auto out = tr.Update(dets, t);
    if (i == 10) {
      a = out[0].track_id;
      b = out[1].track_id;
      ASSERT_GT(a, 0);
      ASSERT_GT(b, 0);
      ASSERT_NE(a, b);
    }
    if (i > 10) {
      EXPECT_EQ(out[0].track_id, a) << "frame " << i;
      if (!hidden) {
        EXPECT_EQ(out[1].track_id, b) << "frame " << i;
      }
    }
  }
}

TEST(ByteTrackerTest, ReversedDetectionOrderDoesNotSwapIds) {
  ByteTracker tr;
  tr.Update({D(100, 100), D(600, 100)}, 0);
  tr.Update({D(100, 100), D(600, 100)}, kDt);
  const auto out = tr.Update({D(600, 100), D(100, 100)}, 2 * kDt);
  EXPECT_EQ(out[0].track_id, 2);
  EXPECT_EQ(out[1].track_id, 1);
}

TEST(ByteTrackerTest, ConfigIsValidated) {
  EXPECT_THROW(TrackerConfigFromConfig(ParseConfigText("mission: {tracker: {min_hits: 0}}", "t")),
               Error);
  EXPECT_THROW(TrackerConfigFromConfig(
                   ParseConfigText("mission: {tracker: {high_conf: 0.1, low_conf: 0.3}}", "t")),
               Error);
  EXPECT_EQ(
      TrackerConfigFromConfig(ParseConfigText("mission: {tracker: {max_age: 7}}", "t")).max_age, 7);
}

TEST(TargetSelectTest, LargestEligibleAndHerd) {
  ByteTracker tr(TrackerConfig{});
  for (int i = 0; i < 2; ++i) {
    tr.Update({D(100, 100, 50, 50), D(500, 300, 120, 90), D(900, 100, 80, 60)}, i * kDt);
  }
  const Track* big = LargestTrack(tr.tracks());
  ASSERT_NE(big, nullptr);
  EXPECT_FLOAT_EQ(big->det.box.cx(), 500);
  const Track* other = LargestTrack(tr.tracks(), [&](const Track& t) { return t.id != big->id; });
  EXPECT_FLOAT_EQ(other->det.box.cx(), 900);
  const HerdStats h = Herd(tr.tracks());
  EXPECT_EQ(h.count, 3);
  EXPECT_NEAR(h.cx, 500, 1e-3);
  EXPECT_NEAR(h.mean_long_side, (50 + 120 + 80) / 3.0, 1e-3);
}

TEST(TargetSelectTest, SpeedInBodyLengths) {
  ByteTracker tr;
  // 100 px long animal moving 200 px/s: 2 body lengths per second.
  for (int i = 0; i < 60; ++i) tr.Update({D(100 + 200.0f * i * kDt, 300, 100, 60)}, i * kDt);
  EXPECT_NEAR(SpeedBodyLengths(tr.tracks()[0]), 2.0, 0.15);
}

TEST(ByteTrackerTest, CameraMotionCompensationKeepsIdsWhileTurning) {
  // A standing animal, 50 px wide, while the camera turns so fast its image
  // jumps 70 px a frame: boxes of consecutive frames do not even overlap.
  const auto run = [](bool compensate) {
    ByteTracker tr;
    const CameraMotion cam = [](const Track&, double dt) {
      return std::make_pair(-70.0 / kDt * dt, 0.0);
    };
    std::vector<int> ids;
    for (int i = 0; i < 30; ++i) {
      const auto out =
          tr.Update({D(3000 - 70.0f * i, 500, 50, 40)}, i * kDt, compensate ? cam : CameraMotion());
      ids.push_back(out[0].track_id);
    }
    return std::make_pair(ids, tr);
  };
  const auto [ids, tr] = run(true);
  for (size_t i = 1; i < ids.size(); ++i) EXPECT_EQ(ids[i], 1) << i;
  EXPECT_NEAR(SpeedBodyLengths(tr.tracks()[0]), 0.0, 0.05);  // its own motion: none
  const auto [raw_ids, raw_tr] = run(false);
  EXPECT_EQ(raw_ids.back(), -1);  // without it, never even confirmed
}

// Between detections the tracks move ahead at their own velocity: the box
// of the last detection shifts by v * dt, the tracker itself stays as it was.
TEST(ByteTrackerTest, PredictedMovesBoxesAtTheTrackVelocityAndChangesNothing) {
  ByteTracker bt;
  double t = 0;
  for (int i = 0; i < 60; ++i, t += kDt) bt.Update({D(100 + 3.0f * i, 200, 80, 60)}, t);
  const double last_t = t - kDt;
  ASSERT_EQ(bt.tracks().size(), 1u);
  const Track before = bt.tracks()[0];
  ASSERT_TRUE(before.updated());
  ASSERT_NEAR(before.vx(), 90.0, 3.0);

  const ByteTracker ahead = bt.Predicted(last_t + 0.5);
  ASSERT_EQ(ahead.tracks().size(), 1u);
  const Track& p = ahead.tracks()[0];
  EXPECT_NEAR(p.det.box.cx() - before.det.box.cx(), before.vx() * 0.5, 1e-2);
  EXPECT_NEAR(p.det.box.cy() - before.det.box.cy(), before.vy() * 0.5, 1e-2);
  EXPECT_NEAR(p.box().cx() - before.box().cx(), before.vx() * 0.5, 1e-2);
  // Same identity and bookkeeping: still seen on its last frame.
  EXPECT_EQ(p.id, before.id);
  EXPECT_EQ(p.hits, before.hits);
  EXPECT_TRUE(p.updated());
  EXPECT_EQ(p.state, TrackState::kTracked);
  // The tracker it came from is untouched.
  EXPECT_EQ(bt.tracks()[0].det.box.cx(), before.det.box.cx());
  EXPECT_EQ(bt.tracks()[0].box().cx(), before.box().cx());
  // Each prediction starts from the last update, not from the one before.
  const ByteTracker again = bt.Predicted(last_t + 0.5);
  EXPECT_EQ(again.tracks()[0].det.box.cx(), p.det.box.cx());
  // Not after the last frame: nothing moves.
  EXPECT_EQ(bt.Predicted(last_t).tracks()[0].det.box.cx(), before.det.box.cx());
  // Camera motion shifts the prediction as it shifts an update's.
  const ByteTracker shifted = bt.Predicted(
      last_t + 0.5, [](const Track&, double dt) { return std::make_pair(-100 * dt, 0.0); });
  EXPECT_NEAR(shifted.tracks()[0].det.box.cx() - p.det.box.cx(), -50, 1e-2);
}

}  // namespace
}  // namespace doac
