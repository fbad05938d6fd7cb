// The one mission loop with scripted parts: a source of hand-made frames on
// an injected clock, a vehicle that records what it was sent.
#include "run/mission_loop.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "run/command_path.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

std::string Scratch(const std::string& name) {
  const std::string dir =
      ::testing::TempDir() + "/doac_run_" + std::to_string(::getpid()) + "_" + name;
  fs::remove_all(dir);
  return dir;
}

Telemetry TelAt(double lat) {
  Telemetry t;
  t.has_gps = t.has_local = true;
  t.lat_deg = lat;
  t.lon_deg = 36.9;
  t.alt_rel_m = 20;
  t.battery_frac = 1;
  return t;
}

// Frames 1..n at 10 Hz on its own clock, each with one box and the
// telemetry of its exposure (lat = frame index), a small image per frame.
class ScriptedSource : public FrameSource {
 public:
  explicit ScriptedSource(int n, double latency_s = 0.05) : n_(n), latency_s_(latency_s) {}
  bool Next(std::optional<Observation>* obs) override {
    obs->reset();
    if (k_ >= n_) return false;
    ++k_;
    now_ = 0.1 * k_;
    Observation o;
    o.frame.frame_idx = k_;
    o.frame.t = 0.1 * (k_ - 1);
    o.frame.width = 640;
    o.frame.height = 360;
    Detection d;
    d.box = {100.f + k_, 100, 104.f + k_, 103};  // a far animal: no standoff
    d.conf = 0.9f;
    o.frame.detections = {d};
    o.frame.telemetry = TelAt(k_);
    o.available_s = now_ - latency_s_;
    o.perceived_s = now_;
    *obs = o;
    return true;
  }
  double Now() override { return now_; }
  cv::Mat ImageOf(int64_t idx) override {
    asked_.push_back(idx);
    cv::Mat m(360, 640, CV_8UC3, cv::Scalar(static_cast<double>(idx), 0, 0));
    return m;
  }
  std::vector<std::string> ClassNames() const override { return {"zebra"}; }
  std::vector<int64_t> asked_;

 private:
  int n_, k_ = 0;
  double now_ = 0, latency_s_;
};

class RecordingVehicle : public Vehicle {
 public:
  Telemetry GetTelemetry() override { return TelAt(-1); }  // "now": never an exposure's
  VehicleStatus GetStatus() override {
    VehicleStatus s;
    s.connected = true;
    s.last_heartbeat_s = Now();
    return s;
  }
  void SendVelocity(const Command& c) override { sent.push_back(c); }
  void TriggerCamera() override { ++triggers; }
  VehicleResult StartOffboard() override { return VehicleResult::Ok(); }
  VehicleResult StopOffboard() override { return VehicleResult::Ok(); }
  VehicleResult Engage() override { return VehicleResult::Ok(); }
  VehicleResult HoldPosition() override { return VehicleResult::Ok(); }
  VehicleResult Land() override { return VehicleResult::Ok(); }
  VehicleResult ReturnToLaunch() override { return VehicleResult::Ok(); }
  double Now() override { return 1000; }  // its own clock: only ages count
  std::vector<Command> sent;
  int triggers = 0;
};

// Moves forward; on frame `fire` captures the box of frame `named`.
class Scripted : public Controller {
 public:
  Scripted(int fire, int named, int done_after = 1 << 30)
      : fire_(fire), named_(named), done_after_(done_after) {}
  ControlOutput Step(const FrameInput& f) override {
    ++steps_;
    ControlOutput out;
    out.cmd.forward = 1;
    out.state = MissionState::kApproach;
    if (f.frame_idx == fire_) {
      CaptureDecision c;
      c.reason = "timeout_best_effort";
      c.box = {10, 20, 110, 90};
      c.frame_idx = named_;
      out.capture = c;
      out.cmd = Command{};
    }
    return out;
  }
  bool Done() const override { return steps_ >= done_after_; }
  std::string Name() const override { return "scripted"; }

 private:
  int fire_, named_, done_after_, steps_ = 0;
};

MissionLoopOptions Options(Vehicle* v, const std::string& dir, std::function<Controller*()> make) {
  MissionLoopOptions o;
  o.make_controller = [make] { return std::unique_ptr<Controller>(make()); };
  o.vehicle = v;
  o.command_path = CommandPathFromConfig(Json::object());
  o.out_dir = dir;
  o.capture.source = "scripted";
  o.log = [](const std::string&) {};
  return o;
}

// The defects of the old live loop: the record and its image came from the
// frame the capture fired on, with the telemetry of the moment of the command.
TEST(MissionLoop, CaptureRecordIsOfTheNamedFrameWithItsExposureTelemetry) {
  const std::string dir = Scratch("named");
  ScriptedSource src(8);
  RecordingVehicle v;
  const MissionResult r =
      RunMission(&src, Options(&v, dir, [] { return new Scripted(/*fire=*/6, /*named=*/3); }));
  ASSERT_EQ(r.captures.size(), 1u);
  const MissionCapture& c = r.captures[0];
  EXPECT_EQ(c.fired_at, 6);
  EXPECT_EQ(c.record.frame_idx, 3);
  EXPECT_DOUBLE_EQ(c.record.t, 0.2);
  ASSERT_TRUE(c.record.telemetry);
  EXPECT_DOUBLE_EQ(c.record.telemetry->lat_deg, 3);  // frame 3's exposure, not the vehicle's now
  EXPECT_EQ(c.record.cls_name, "zebra");
  EXPECT_EQ(c.record.profile, "scripted");
  ASSERT_EQ(src.asked_, std::vector<int64_t>{3});  // the image of frame 3
  EXPECT_EQ(v.triggers, 1);
  // The files say the same: JSON of frame 3, EXIF latitude 3.
  const Json j = Json::parse(ReadFile(c.files.json));
  EXPECT_EQ(j.at("frame").get<int64_t>(), 3);
  EXPECT_NEAR(ReadExif(c.files.frame_jpg).lat_deg, 3, 1e-6);
  fs::remove_all(dir);
}

// Abuse (issue 26): live flight keeps the images of its last 90 perceived
// frames only, so a timeout capture naming an older frame had no image.
// Like LiveSource, this source hands each frame's image over with it and
// forgets it two frames later.
class ForgetfulSource : public ScriptedSource {
 public:
  using ScriptedSource::ScriptedSource;
  bool Next(std::optional<Observation>* obs) override {
    if (!ScriptedSource::Next(obs)) return false;
    newest_ = (*obs)->frame.frame_idx;
    (*obs)->image = cv::Mat(360, 640, CV_8UC3, cv::Scalar(20.0 * newest_, 0, 0));
    return true;
  }
  cv::Mat ImageOf(int64_t idx) override {
    ScriptedSource::ImageOf(idx);
    if (idx + 2 < newest_) return cv::Mat();  // gone
    return cv::Mat(360, 640, CV_8UC3, cv::Scalar(20.0 * idx, 0, 0));
  }

 private:
  int64_t newest_ = 0;
};

// Holds frame `named` for its capture at frame `fire` (the paper's best box).
class Holding : public Scripted {
 public:
  Holding(int fire, int named) : Scripted(fire, named), named_(named) {}
  ControlOutput Step(const FrameInput& f) override {
    if (f.frame_idx == named_) holding_ = true;
    return Scripted::Step(f);
  }
  int64_t HeldCaptureFrame() const override { return holding_ ? named_ : 0; }

 private:
  int named_;
  bool holding_ = false;
};

TEST(MissionLoop, ACaptureKeepsItsFramesImageWhateverItsAge) {
  const std::string dir = Scratch("held");
  ForgetfulSource src(12);
  RecordingVehicle v;
  MissionLoopOptions o = Options(&v, dir, [] { return new Holding(/*fire=*/11, /*named=*/3); });
  o.history_frames = 2;  // the frame itself is long gone from the loop's history too
  const MissionResult r = RunMission(&src, o);
  ASSERT_EQ(r.captures.size(), 1u);
  const MissionCapture& c = r.captures[0];
  EXPECT_EQ(c.fired_at, 11);
  EXPECT_EQ(c.record.frame_idx, 3);
  ASSERT_TRUE(c.record.telemetry);
  EXPECT_DOUBLE_EQ(c.record.telemetry->lat_deg, 3);
  EXPECT_TRUE(src.asked_.empty());  // the loop held the image: no need to ask
  ASSERT_FALSE(c.files.frame_jpg.empty());
  const cv::Mat jpg = cv::imread(c.files.frame_jpg);
  ASSERT_FALSE(jpg.empty());
  EXPECT_NEAR(cv::mean(jpg)[0], 60, 3);  // frame 3's image (blue 20 * 3)
  fs::remove_all(dir);
}

TEST(MissionLoop, EveryCommandGoesThroughTheCommandPathToTheVehicle) {
  ScriptedSource src(5);
  RecordingVehicle v;
  MissionLoopOptions o = Options(&v, "", [] { return new Scripted(99, 0); });
  o.command_path.safety.max_speed_mps = 0.5;  // the limiter clamps forward 1 -> 0.5
  const MissionResult r = RunMission(&src, o);
  ASSERT_EQ(v.sent.size(), 6u);
  for (int i = 0; i < 5; ++i) EXPECT_FLOAT_EQ(v.sent[i].forward, 0.5f);
  EXPECT_TRUE(v.sent.back().IsZero());  // the hover at the end
  EXPECT_EQ(r.commands, 5);
  EXPECT_EQ(r.limited_ticks, 5);
  EXPECT_TRUE(r.flags_seen & kClampSpeed);
}

TEST(MissionLoop, LatencyIsAvailableToCommandOnTheLoopClock) {
  const std::string dir = Scratch("latency");
  ScriptedSource src(4, /*latency_s=*/0.25);
  RecordingVehicle v;
  const MissionResult r = RunMission(&src, Options(&v, dir, [] { return new Scripted(99, 0); }));
  ASSERT_EQ(r.latency_ms.size(), 4u);
  for (double ms : r.latency_ms) EXPECT_NEAR(ms, 250, 1e-6);
  std::istringstream in(ReadFile(dir + "/events.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "latency_ms");
  int rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(line.substr(line.rfind(',') + 1), "250") << line;
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  fs::remove_all(dir);
}

class Counting : public MissionObserver {
 public:
  void OnFrame(const FrameEvent& e) override {
    ++frames;
    if (e.output) ++stepped;
    if (e.sent) last_sent = e.sent->cmd;
  }
  void OnCapture(const MissionCapture& c) override { captured.push_back(c.record.frame_idx); }
  void OnEnd(const MissionResult& r) override { ends += 1 + static_cast<int>(r.ticks) * 0; }
  int frames = 0, stepped = 0, ends = 0;
  std::vector<int64_t> captured;
  Command last_sent;
};

TEST(MissionLoop, ObserversAreAListAndWhenDoneHovers) {
  ScriptedSource src(10);
  RecordingVehicle v;
  MissionLoopOptions o = Options(&v, "", [] { return new Scripted(2, 0, /*done_after=*/3); });
  o.when_done = WhenDone::kHover;
  Counting a, b;
  o.observers = {&a, &b};
  const MissionResult r = RunMission(&src, o);
  for (const Counting* c : {&a, &b}) {
    EXPECT_EQ(c->frames, 10);
    EXPECT_EQ(c->stepped, 3);  // done after 3 frames: the rest hover on
    EXPECT_EQ(c->captured, std::vector<int64_t>{2});
    EXPECT_EQ(c->ends, 1);
    EXPECT_TRUE(c->last_sent.IsZero());
  }
  EXPECT_EQ(r.ticks, 10);
  ASSERT_EQ(v.sent.size(), 11u);  // 10 ticks and the hover at the end
  EXPECT_FLOAT_EQ(v.sent[0].forward, 1);
  EXPECT_TRUE(v.sent[1].IsZero());  // the capture frame
  EXPECT_TRUE(v.sent[5].IsZero());
  EXPECT_EQ(r.end_reason, "source_end");

  ScriptedSource again(10);
  MissionLoopOptions stop = Options(&v, "", [] { return new Scripted(2, 0, 3); });
  EXPECT_EQ(RunMission(&again, stop).end_reason, "done");
}

TEST(MissionLoop, ReplayWithoutVehicleLogsTheControllersCommand) {
  const std::string dir = Scratch("replay");
  ScriptedSource src(3);
  MissionLoopOptions o = Options(nullptr, dir, [] { return new Scripted(99, 0); });
  const MissionResult r = RunMission(&src, o);
  EXPECT_EQ(r.commands, 0);
  EXPECT_EQ(r.frames, 3);
  EXPECT_FALSE(fs::exists(dir + "/safety.csv"));
  const std::string events = ReadFile(dir + "/events.csv");
  EXPECT_EQ(std::count(events.begin(), events.end(), '\n'), 4);
  fs::remove_all(dir);
}

// Ticks at 30 Hz on its own clock; a perceived frame on every `every`-th
// tick from the first (only the first when `every` is 0), on a video clock
// 10 s ahead of the loop's, arriving 50 ms before it is handed over.
class SparseSource : public FrameSource {
 public:
  SparseSource(int ticks, int every) : n_(ticks), every_(every) {}
  bool Next(std::optional<Observation>* obs) override {
    obs->reset();
    if (k_ >= n_) return false;
    ++k_;
    now_ = k_ / 30.0;
    if (k_ == 1 || (every_ > 0 && (k_ - 1) % every_ == 0)) {
      Observation o;
      o.frame.frame_idx = k_;
      o.frame.t = 10 + k_ / 30.0;
      o.frame.width = 640;
      o.frame.height = 360;
      Detection d;
      d.box = {100, 100, 104, 103};
      d.conf = 0.9f;
      o.frame.detections = {d};
      o.available_s = now_ - 0.05;
      o.perceived_s = now_;
      *obs = o;
    }
    return true;
  }
  double Now() override { return now_; }
  cv::Mat ImageOf(int64_t) override { return cv::Mat(); }
  std::vector<std::string> ClassNames() const override { return {"zebra"}; }

 private:
  int n_, every_, k_ = 0;
  double now_ = 0;
};

// Steps forward at 1 m/s; predicts forward at 0.25 m/s, with a capture the
// loop must not act on.
class Predicting : public Controller {
 public:
  explicit Predicting(std::vector<double>* asked) : asked_(asked) {}
  ControlOutput Step(const FrameInput&) override {
    ControlOutput out;
    out.cmd.forward = 1;
    return out;
  }
  std::optional<ControlOutput> Predict(double t, const std::optional<Telemetry>&) const override {
    asked_->push_back(t);
    ControlOutput out;
    out.cmd.forward = 0.25f;
    CaptureDecision c;
    c.reason = "ratio_threshold";
    out.capture = c;
    return out;
  }
  bool Done() const override { return false; }
  std::string Name() const override { return "predicting"; }

 private:
  std::vector<double>* asked_;
};

struct Decisions : public MissionObserver {
  void OnFrame(const FrameEvent& e) override {
    predicted.push_back(e.predicted);
    age_ms.push_back(e.perception_age_ms);
    decided.push_back(e.output != nullptr);
  }
  std::vector<bool> predicted, decided;
  std::vector<double> age_ms;
};

TEST(MissionLoop, PredictionsBetweenFramesCarryTheirAgeAndNeverCapture) {
  SparseSource src(12, 4);  // frames on ticks 1, 5, 9
  RecordingVehicle v;
  std::vector<double> asked;
  MissionLoopOptions o = Options(&v, "", [&] { return new Predicting(&asked); });
  o.predict = true;
  Decisions d;
  o.observers = {&d};
  const MissionResult r = RunMission(&src, o);
  EXPECT_EQ(r.frames, 3);
  EXPECT_EQ(r.predicted, 9);
  EXPECT_EQ(r.decisions, 12);
  ASSERT_EQ(r.decision_age_ms.size(), 12u);
  ASSERT_EQ(asked.size(), 9u);
  ASSERT_EQ(d.predicted.size(), 12u);
  int p = 0;
  for (int k = 1; k <= 12; ++k) {
    const int basis = 1 + 4 * ((k - 1) / 4);  // the frame stepped on last
    EXPECT_EQ(d.predicted[k - 1], k != basis) << k;
    EXPECT_TRUE(d.decided[k - 1]);
    // Arrival of the frame behind the decision to its command.
    EXPECT_NEAR(d.age_ms[k - 1], 1000 * ((k - basis) / 30.0 + 0.05), 1e-6) << k;
    EXPECT_NEAR(r.decision_age_ms[k - 1], d.age_ms[k - 1], 1e-9);
    // The frame's time moved on by the loop clock since the frame arrived.
    if (k != basis) {
      EXPECT_NEAR(asked[p++], 10 + k / 30.0 + 0.05, 1e-9) << k;
    }
  }
  EXPECT_TRUE(r.captures.empty());
  EXPECT_EQ(v.triggers, 0);
  ASSERT_EQ(v.sent.size(), 13u);  // 12 ticks and the hover at the end
  EXPECT_FLOAT_EQ(v.sent[0].forward, 1);
  EXPECT_FLOAT_EQ(v.sent[1].forward, 0.25f);  // the prediction flew
  EXPECT_FLOAT_EQ(v.sent[4].forward, 1);
  // Frame latencies stay those of the perceived frames.
  ASSERT_EQ(r.latency_ms.size(), 3u);
  for (double ms : r.latency_ms) EXPECT_NEAR(ms, 50, 1e-6);

  // Off: the command is held, nothing is predicted.
  SparseSource again(12, 4);
  asked.clear();
  MissionLoopOptions off = Options(&v, "", [&] { return new Predicting(&asked); });
  const MissionResult h = RunMission(&again, off);
  EXPECT_TRUE(asked.empty());
  EXPECT_EQ(h.predicted, 0);
  EXPECT_EQ(h.decisions, 3);
}

// The stale-perception watch ages from the newest perceived frame, not from
// the newest prediction: one frame, then 2 s of predictions, then a hover.
TEST(MissionLoop, StalePerceptionWatchIsNotFooledByPredictions) {
  SparseSource src(60, 0);
  RecordingVehicle v;
  std::vector<double> asked;
  MissionLoopOptions o = Options(&v, "", [&] { return new Predicting(&asked); });
  o.predict = true;
  o.command_path.safety.perception_timeout_s = 0.5;
  const MissionResult r = RunMission(&src, o);
  // The supervisor holds once the frame is 0.5 s old: ticks 2..16 predicted.
  EXPECT_EQ(r.predicted, 15) << r.failsafe;
  EXPECT_NE(r.failsafe.find("stale_perception"), std::string::npos) << r.failsafe;
  ASSERT_EQ(v.sent.size(), 61u);
  EXPECT_FLOAT_EQ(v.sent[5].forward, 0.25f);  // 0.13 s after the frame: the prediction
  for (size_t i = 20; i < 60; ++i) EXPECT_TRUE(v.sent[i].IsZero()) << i;  // > 0.5 s: hover
}

// The range estimate needs no ground truth and no altitude: on the ground
// (alt 0) a big box still stops motion toward the animal.
TEST(CommandPath, StandoffHoldsWithoutAltitude) {
  CommandPath path(CommandPathFromConfig(Json::object()));
  FrameInput f;
  f.width = 3840;
  f.height = 2160;
  Detection d;
  d.box = {1420, 700, 2420, 1400};  // a zebra 1000 px wide straight ahead: a few metres
  f.detections = {d};
  Telemetry tel;
  tel.alt_rel_m = 0;
  GuardInputs g;
  g.now_s = 1;
  g.last_perception_s = 1;
  g.last_heartbeat_s = 1;
  g.telemetry = tel;
  g.frame = &f;
  Command fwd;
  fwd.forward = 2;
  const SafetyResult r = path.Guard(fwd, g, nullptr);
  EXPECT_TRUE(r.flags & kStandoff) << r.Describe();
  EXPECT_NEAR(r.cmd.forward, 0, 1e-4);
  // Far away (a small box) it passes.
  f.detections[0].box = {1900, 1000, 1940, 1025};
  EXPECT_FALSE(path.Guard(fwd, g, nullptr).flags & kStandoff);
}

}  // namespace
}  // namespace doac
