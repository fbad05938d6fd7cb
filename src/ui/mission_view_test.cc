#include "ui/mission_view.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "ui/test_util.h"

namespace doac::ui {
namespace {

namespace mv = doac::mavlink;

struct Tick {
  Observation obs;
  ControlOutput out;
  SafetyResult sent;
  FrameEvent Event(int64_t k) {
    obs.frame.frame_idx = k;
    obs.frame.t = k / 30.0;
    obs.frame.width = 640, obs.frame.height = 360;
    Telemetry t;
    t.has_local = true;
    t.north_m = k;
    obs.frame.telemetry = t;
    FrameEvent e;
    e.now_s = k / 30.0;
    e.tick = k;
    e.observation = &obs;
    e.output = &out;
    e.telemetry = t;
    e.sent = &sent;
    e.latency_ms = 5;
    return e;
  }
};

TEST(MissionView, FeedsTheLivePageAndTheGroundStation) {
  LiveState live;
  std::vector<mv::Message> sent;
  GcsReporter gcs([&](const mv::Message& m) { sent.push_back(m); });
  std::atomic<bool> hold{false};
  int painted = 0;
  MissionViewOptions o;
  o.live = &live;
  o.gcs = &gcs;
  o.hold = &hold;
  o.painter = [&](int64_t) {
    return [&painted] {
      ++painted;
      return cv::Mat(36, 64, CV_8UC3, cv::Scalar(1, 2, 3));
    };
  };
  o.link = [] {
    LiveLink l;
    l.connected = true;
    l.mode = "OFFBOARD";
    return l;
  };
  MissionView view(o);
  Tick t;
  t.out.state = MissionState::kApproach;
  t.out.cmd.forward = 2;
  t.out.has_target = true;
  t.sent.cmd.forward = 1.5f;
  t.sent.flags = kClampSpeed;  // a clamp is no failsafe
  t.obs.dropped_before = 2;
  view.OnFrame(t.Event(1));
  Json s = live.StateJson();
  EXPECT_EQ(s["state"], "APPROACH");
  EXPECT_DOUBLE_EQ(s["command"]["forward"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(s["asked"]["forward"].get<double>(), 2.0);
  EXPECT_EQ(s["failsafe"], "");
  EXPECT_EQ(s["link"]["mode"], "OFFBOARD");
  EXPECT_EQ(s["frames_dropped"], 2);
  EXPECT_EQ(painted, 0);  // drawn only when the page asks
  uint64_t seq;
  ASSERT_TRUE(live.LatestFrame(&seq).render);
  // The operator holds: the loop pauses (no controller output), the view says HOLD.
  hold = true;
  t.sent.cmd = Command{};
  t.sent.flags = kAbort;
  t.sent.hover = true;
  FrameEvent e = t.Event(2);
  e.output = nullptr;
  view.OnFrame(e);
  s = live.StateJson();
  EXPECT_EQ(s["state"], "HOLD");
  EXPECT_EQ(s["holding"], true);
  EXPECT_EQ(s["failsafe"], "");  // the operator's own abort
  EXPECT_DOUBLE_EQ(s["command"]["forward"].get<double>(), 0.0);
  EXPECT_TRUE(s["target"].is_null());  // the controller did not step: nothing to show
  // A watchdog is a failsafe.
  hold = false;
  t.sent.flags = kStalePerception;
  view.OnFrame(t.Event(3));
  EXPECT_EQ(live.StateJson()["failsafe"], "stale_perception");
  MissionCapture c;
  c.record.frame_idx = 3;
  c.record.reason = "ratio_threshold";
  c.files.frame_jpg = "/r/captures/capture_000003.jpg";
  view.OnCapture(c);
  MissionResult r;
  r.end_reason = "duration";
  view.OnEnd(r);
  EXPECT_TRUE(live.ended());
  EXPECT_EQ(live.StateJson()["captures"], 1);
  std::vector<std::string> texts;
  int images = 0;
  for (const auto& m : sent) {
    if (auto* st = std::get_if<mv::StatusText>(&m)) texts.push_back(st->text);
    if (std::holds_alternative<mv::CameraImageCaptured>(m)) ++images;
  }
  const std::vector<std::string> want = {"doac: APPROACH",
                                         "doac: APPROACH -> HOLD",
                                         "doac: operator hold",
                                         "doac: HOLD -> APPROACH",
                                         "doac failsafe: stale_perception",
                                         "doac: operator resume",
                                         "doac: capture 1 ratio_threshold",
                                         "doac: mission end (duration)"};
  EXPECT_EQ(texts, want);
  EXPECT_EQ(images, 1);
}

TEST(TrackLog, WritesTheDronesTrackForTheReview) {
  const std::string path = testing_util::ScratchDir() + "/track.csv";
  {
    TrackLog log(path);
    Tick t;
    for (int k = 1; k <= 90; ++k) {
      FrameEvent e = t.Event(k);
      e.telemetry.north_m = 0.1 * k;  // 3 m/s at 30 fps
      t.obs.frame.telemetry->north_m = 0.1 * k;
      log.OnFrame(e);
    }
    log.OnEnd(MissionResult{});
  }
  const CsvTable t = ReadCsvTable(path);
  EXPECT_EQ(t.Column("north_m"), 2);
  // A row per 0.25 m moved: 9 m in 36 steps, give or take the first.
  EXPECT_GE(t.rows.size(), 30u);
  EXPECT_LE(t.rows.size(), 37u);
  EXPECT_EQ(t.Get(0, "frame_idx"), "1");
}

TEST(RealTimePacer, WaitsUntilWallTimeCatchesUpWithTheLoopClock) {
  double wall = 100.0;
  std::vector<double> sleeps;
  RealTimePacer pacer(
      2.0, [&] { return wall; },
      [&](double until) {
        sleeps.push_back(until);
        wall = until;
      });
  FrameEvent e;
  e.now_s = 10;
  pacer.OnFrame(e);  // starts the clock
  e.now_s = 11;      // one loop second = half a wall second at speed 2
  pacer.OnFrame(e);
  ASSERT_EQ(sleeps.size(), 1u);
  EXPECT_DOUBLE_EQ(sleeps[0], 100.5);
  wall = 110;  // the loop fell behind: no sleep
  e.now_s = 12;
  pacer.OnFrame(e);
  EXPECT_EQ(sleeps.size(), 1u);
}

}  // namespace
}  // namespace doac::ui
