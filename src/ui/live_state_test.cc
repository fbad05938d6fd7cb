#include "ui/live_state.h"

#include <gtest/gtest.h>

#include "mavlink/messages.h"

namespace doac::ui {
namespace {

LiveFrame Frame(int64_t k, MissionState s, double north = 0) {
  LiveFrame f;
  f.frame_idx = k;
  f.t = k / 30.0;
  f.width = 640, f.height = 360;
  f.out.state = s;
  Telemetry t;
  t.has_local = true;
  t.north_m = north;
  t.alt_rel_m = 20;
  t.battery_frac = 0.8;
  f.telemetry = t;
  return f;
}

TEST(LiveState, KeepsOnlyTheNewestFrameAndCountsThem) {
  LiveState live;
  EXPECT_EQ(live.StateJson()["state"], "WAITING");
  for (int k = 1; k <= 500; ++k) live.PublishFrame(Frame(k, MissionState::kSearch));
  uint64_t seq = 0;
  EXPECT_EQ(live.LatestFrame(&seq).frame_idx, 500);
  EXPECT_EQ(seq, 500u);
  const Json s = live.StateJson();
  EXPECT_EQ(s["frame"], 500);
  EXPECT_EQ(s["state"], "SEARCH");
  EXPECT_DOUBLE_EQ(s["telemetry"]["battery_pct"].get<double>(), 80.0);
  EXPECT_FALSE(live.WaitForFrame(500, 0.01));  // nothing newer
  EXPECT_TRUE(live.WaitForFrame(499, 0.0));
}

TEST(LiveState, StateChangesFailsafesAndCapturesBecomeEvents) {
  LiveState live;
  live.PublishFrame(Frame(1, MissionState::kSearch));
  live.PublishFrame(Frame(2, MissionState::kSearch));
  live.PublishFrame(Frame(3, MissionState::kApproach));
  LiveFrame f = Frame(4, MissionState::kApproach);
  f.failsafe = "hold: stale perception";
  live.PublishFrame(f);
  f = Frame(5, MissionState::kApproach);
  f.failsafe = "land: battery critical";
  live.PublishFrame(f);
  live.PublishFrame(Frame(6, MissionState::kApproach));
  CaptureRecord rec;
  rec.frame_idx = 6, rec.t = 0.2, rec.reason = "ratio_threshold", rec.track_id = 3;
  rec.pose = Pose::kLeft;
  live.PublishCapture(rec, {"/x/capture_000006_id3.jpg", "/x/capture_000006_id3_crop.jpg", ""});
  const Json sent = live.EventsJson(0);
  ASSERT_EQ(sent.size(), 6u);
  EXPECT_EQ(sent[0]["text"], "doac: SEARCH");
  EXPECT_EQ(sent[1]["text"], "doac: SEARCH -> APPROACH");
  EXPECT_EQ(sent[1]["severity"], mavlink::kSeverityInfo);
  EXPECT_EQ(sent[2]["text"], "doac failsafe: hold: stale perception");
  EXPECT_EQ(sent[2]["severity"], mavlink::kSeverityWarning);
  EXPECT_EQ(sent[3]["severity"], mavlink::kSeverityCritical);  // landing
  EXPECT_EQ(sent[4]["text"], "doac: failsafe cleared");
  EXPECT_EQ(sent[5]["text"], "doac: capture 1 id3 left ratio_threshold");
  EXPECT_EQ(sent[5]["severity"], mavlink::kSeverityNotice);
  const Json log = live.EventsJson(4);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1]["kind"], "capture");
  EXPECT_EQ(live.StateJson()["captures"], 1);
  // Only the published files are served, by name.
  EXPECT_EQ(live.CaptureFilePath("capture_000006_id3_crop.jpg"), "/x/capture_000006_id3_crop.jpg");
  EXPECT_EQ(live.CaptureFilePath("events.csv"), "");
  EXPECT_EQ(live.CapturesJson()[0]["reason"], "ratio_threshold");
}

TEST(LiveState, HoldIsTheOperatorsAndShowsInTheLog) {
  LiveState live;
  EXPECT_FALSE(live.hold_requested());
  live.RequestHold(true);
  EXPECT_TRUE(live.hold_requested());
  std::atomic<bool> loop_pause{false};  // the mission loop's flag
  LiveStateOptions o;
  o.hold_flag = &loop_pause;
  LiveState wired(o);
  wired.RequestHold(true);
  EXPECT_TRUE(loop_pause.load());
  LiveFrame f = Frame(1, MissionState::kHold);
  f.hold = true;
  live.PublishFrame(f);
  const Json log = live.EventsJson(0);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1]["text"], "doac: operator hold");
  EXPECT_EQ(live.StateJson()["holding"], true);
  live.RequestHold(false);
  EXPECT_FALSE(live.hold_requested());
}

TEST(LiveState, TrackIsThinnedButKeepsItsExtent) {
  LiveStateOptions o;
  o.max_track_points = 100;
  o.track_step_m = 1.0;
  LiveState live(o);
  for (int k = 1; k <= 1000; ++k) live.PublishFrame(Frame(k, MissionState::kSearch, 0.5 * k));
  const Json plan = live.PlanJson();
  EXPECT_LE(plan["track"].size(), 102u);
  EXPECT_GE(plan["track"].size(), 40u);
  EXPECT_NEAR(plan["track"][0][0].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(plan["drone"]["n"].get<double>(), 500, 1e-9);
}

TEST(LiveState, ThePlanShowsEveryRosteredAnimalWithItsFlanks) {
  LiveState live;
  LiveFrame f = Frame(1, MissionState::kOrient, 0);
  f.telemetry->has_gps = true;
  f.telemetry->lat_deg = 0.29;
  f.telemetry->lon_deg = 36.90;
  live.PublishFrame(f);  // the plan's origin: local (0, 0) at this fix
  LiveFrame g = Frame(2, MissionState::kOrient, 0);
  g.telemetry = f.telemetry;
  const double ten_m_north = 0.29 + 10.0 / 6371008.8 * 180.0 / M_PI;
  g.roster = Json::parse(R"({"individuals": [
      {"id": 1, "track_ids": [4], "in_sight": true, "state": "done", "target": false,
       "flanks": {"left": {"frames": 3}, "right": {"frames": 2}}, "heading_deg": 90,
       "position": {"lat_deg": )" +
                         std::to_string(ten_m_north) + R"(, "lon_deg": 36.9}},
      {"id": 2, "track_ids": [5], "in_sight": true, "state": "available", "position": null},
      {"id": 3, "track_ids": [6, 9], "in_sight": false, "state": "cooling_down",
       "flanks": {"left": {"frames": 1}}, "heading_deg": null,
       "position": {"lat_deg": 0.29, "lon_deg": 36.9}}]})");
  live.PublishFrame(g);
  const Json plan = live.PlanJson();
  ASSERT_EQ(plan["animals"].size(), 2u);  // the one without a position is left out
  const Json& a = plan["animals"][0];
  EXPECT_EQ(a["id"], 1);
  EXPECT_EQ(a["track"], 4);
  EXPECT_NEAR(a["n"].get<double>(), 10.0, 0.05);
  EXPECT_EQ(a["state"], "done");
  EXPECT_EQ(a["flanks"], Json::array({"left", "right"}));
  EXPECT_EQ(plan["animals"][1]["track"], -1);  // out of sight
  EXPECT_TRUE(plan["animals"][1]["heading_deg"].is_null());
}

TEST(LiveState, EstimatesTheTargetsPositionOnThePlan) {
  LiveState live;
  LiveFrame f = Frame(1, MissionState::kApproach, 10);
  f.telemetry->yaw_rad = M_PI / 2;  // facing east
  f.out.has_target = true;
  f.out.target_track = 4;
  f.out.target_range_m = 20;
  f.out.target_bearing_rad = 0;
  live.PublishFrame(f);
  const Json a = live.PlanJson()["animals"];
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0]["track"], 4);
  EXPECT_NEAR(a[0]["n"].get<double>(), 10, 1e-9);
  EXPECT_NEAR(a[0]["e"].get<double>(), 20, 1e-9);
}

}  // namespace
}  // namespace doac::ui
