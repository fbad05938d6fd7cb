// The fault matrix in software in the loop: `doac fly`'s RunFly, with a real
// TorchScript detector (the red-blob fixture) on a real video, flying the
// simulated PX4 autopilot over loopback UDP through the production
// MavlinkVehicle. Each test injects one fault mid-mission and measures, on
// the monotonic clock, what the failsafe supervisor did and the time from
// the fault to the first setpoint (or command) of that action. Each prints
// one "FAULT_MATRIX|..." row; docs/flight.md's table is made of them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "perception/fixture_models.h"
#include "run/fly.h"
#include "sim/world.h"
#include "simlink/sim_autopilot.h"
#include "vehicle/mavlink_vehicle.h"

namespace doac {
namespace {

std::string Scratch(const std::string& name) {
  const std::string dir =
      ::testing::TempDir() + "/doac_faults_" + name + "_" + std::to_string(::getpid());
  MakeDirs(dir);
  return dir;
}

// What doac sent, with times, shared beyond the vehicle's lifetime.
struct SentLog {
  enum Kind { kSetpoint, kReturn, kLand, kStop, kModeLost };
  struct Entry {
    double t;
    Kind kind;
    Command cmd;
  };
  std::mutex mu;
  std::condition_variable cv;
  std::vector<Entry> entries;
  int setpoints = 0;

  void Add(Kind k, const Command& c = Command{}) {
    std::lock_guard<std::mutex> lock(mu);
    entries.push_back({MonotonicSeconds(), k, c});
    if (k == kSetpoint) ++setpoints;
    cv.notify_all();
  }
  // Waits (on events, not a fixed time) until `done` holds or `timeout_s`.
  bool WaitFor(const std::function<bool()>& done, double timeout_s) {
    std::unique_lock<std::mutex> lock(mu);
    return cv.wait_for(lock, std::chrono::duration<double>(timeout_s), done);
  }
};

// The production MavlinkVehicle, every command recorded on its way out.
class RecordingVehicle : public Vehicle {
 public:
  RecordingVehicle(std::unique_ptr<MavlinkVehicle> v, std::shared_ptr<SentLog> log)
      : v_(std::move(v)), log_(std::move(log)) {}
  Telemetry GetTelemetry() override { return v_->GetTelemetry(); }
  VehicleStatus GetStatus() override {
    const VehicleStatus s = v_->GetStatus();
    if (in_control_ && !s.in_control) log_->Add(SentLog::kModeLost);  // a heartbeat said so
    in_control_ = s.in_control;
    return s;
  }
  void SendVelocity(const Command& c) override {
    const bool on = v_->GetStatus().streaming;
    v_->SendVelocity(c);
    if (on) log_->Add(SentLog::kSetpoint, c);  // only what can reach the autopilot
  }
  void TriggerCamera() override { v_->TriggerCamera(); }
  VehicleResult StartOffboard() override { return v_->StartOffboard(); }
  VehicleResult StopOffboard() override {
    log_->Add(SentLog::kStop);
    return v_->StopOffboard();
  }
  VehicleResult Engage() override { return v_->Engage(); }
  VehicleResult BeginClimb(double alt_m) override { return v_->BeginClimb(alt_m); }
  VehicleResult HoldPosition() override { return v_->HoldPosition(); }
  VehicleResult Land() override {
    log_->Add(SentLog::kLand);
    return v_->Land();
  }
  VehicleResult ReturnToLaunch() override {
    log_->Add(SentLog::kReturn);
    return v_->ReturnToLaunch();
  }
  double Now() override { return v_->Now(); }

 private:
  std::unique_ptr<MavlinkVehicle> v_;
  std::shared_ptr<SentLog> log_;
  bool in_control_ = false;
};

// Switches shared by the faulty parts and the injector.
struct Faults {
  std::atomic<bool> freeze_perception{false};
  std::atomic<bool> video_throws{false};
  std::atomic<bool> video_stalls{false};
  std::atomic<bool> abort{false};
  std::atomic<bool> throw_in_loop{false};
  std::atomic<bool> perception_throws{false};
  std::mutex mu;
  std::condition_variable cv;
  // Sets a switch and wakes whoever waits on it.
  void Set(std::atomic<bool>* flag, bool on) {
    {
      std::lock_guard<std::mutex> lock(mu);
      *flag = on;
    }
    cv.notify_all();
  }
  // Blocks while `flag` is on (the injector always releases it).
  void WaitWhile(const std::atomic<bool>& flag) {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return !flag; });
  }
};

// A perceiver that stops answering while frozen (a hung model).
class FreezablePerceiver : public Perceiver {
 public:
  FreezablePerceiver(std::unique_ptr<Perceiver> p, Faults* f) : p_(std::move(p)), f_(f) {}
  std::vector<Detection> Process(const cv::Mat& bgr) override {
    f_->WaitWhile(f_->freeze_perception);
    if (f_->perception_throws) {  // as TorchScript does: many lines
      throw std::runtime_error(
          "The following operation failed in the TorchScript interpreter.\n"
          "Traceback of TorchScript (most recent call last):\n  File \"code/__torch__.py\"");
    }
    return p_->Process(bgr);
  }
  const std::vector<std::string>& DetClasses() const override { return p_->DetClasses(); }
  bool HasPose() const override { return p_->HasPose(); }

 private:
  std::unique_ptr<Perceiver> p_;
  Faults* f_;
};

// A video that throws (an RTSP read error) or stalls (a frozen stream).
class FaultyVideo : public VideoSource {
 public:
  FaultyVideo(std::unique_ptr<VideoSource> v, Faults* f) : v_(std::move(v)), f_(f) {}
  bool Read(VideoFrame* frame) override {
    if (f_->video_throws) throw Error("rtsp://192.168.53.1/live: read error (injected)");
    f_->WaitWhile(f_->video_stalls);
    return v_->Read(frame);
  }
  bool ReadAt(int64_t i, VideoFrame* frame) override { return v_->ReadAt(i, frame); }
  double fps() const override { return v_->fps(); }
  int width() const override { return v_->width(); }
  int height() const override { return v_->height(); }
  int64_t frame_count() const override { return v_->frame_count(); }
  int64_t dropped() const override { return v_->dropped(); }
  bool live() const override { return v_->live(); }
  const std::string& name() const override { return v_->name(); }

 private:
  std::unique_ptr<VideoSource> v_;
  Faults* f_;
};

// A control loop that throws once (a log line that fails).
class ThrowingObserver : public MissionObserver {
 public:
  explicit ThrowingObserver(Faults* f) : f_(f) {}
  void OnFrame(const FrameEvent&) override {
    if (f_->throw_in_loop.exchange(false)) throw Error("events.csv: No space left on device");
  }

 private:
  Faults* f_;
};

struct Outcome {
  std::string action;  // of the first failsafe action after the fault
  std::string cause;
  double react_s = -1;  // fault -> first setpoint / command of that action
  int setpoints_after_stop = 0;
  double seen_to_stop_s = -1;  // the vehicle reported the mode -> doac stopped commanding
  FlySummary summary;
  std::string error;         // RunFly's exception, if any
  std::string summary_json;  // fly_summary.json as written
};

// Flies a mission, injects a fault once doac has commanded for 1.5 s, and
// measures the reaction. `inject` and `release` run on the injector thread.
// The fault lasts `lasts` more commands (hover included) before `release`.
Outcome Fly(const std::string& name, const std::function<void(SimAutopilot*, Faults*)>& inject,
            const std::function<void(SimAutopilot*, Faults*)>& release = {}, size_t lasts = 30) {
  const std::string dir = Scratch(name);
  const std::string video = dir + "/red_blob.avi";
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(640, 360));
    for (int i = 0; i < 180; ++i) {
      cv::Mat f(360, 640, CV_8UC3, cv::Scalar(40, 140, 60));
      const int s = 40 + i / 3;
      cv::rectangle(f, cv::Rect(300 - s / 2 + i / 2, 180 - s / 3, s, 2 * s / 3),
                    cv::Scalar(20, 20, 230), cv::FILLED);
      w.write(f);
    }
  }
  const std::string detector = dir + "/red_blob.torchscript";
  WriteRedBlobDetector(detector, {"zebra"}, 320);

  sim::World world(sim::WorldConfig{}, 1);
  SimAutopilot ap(&world, "udp://:0", SimAutopilotConfig{});
  std::atomic<bool> ap_stop{false};
  std::thread ap_thread([&] { ap.Run(ap_stop, 100); });
  auto log = std::make_shared<SentLog>();
  Faults faults;
  ThrowingObserver thrower(&faults);

  FlyOptions o;
  o.video = video;
  o.perception.detector_path = detector;
  o.perception.threads = 1;
  o.out_dir = dir + "/out";
  o.takeoff_alt_m = 5;  // airborne at 15 m: engage only
  o.max_seconds = 5;
  o.abort = &faults.abort;
  o.observers = {&thrower};
  const std::string url = "udp://127.0.0.1:" + std::to_string(ap.port());
  o.make_vehicle = [&] {
    return std::make_unique<RecordingVehicle>(
        std::make_unique<MavlinkVehicle>(url, MavlinkVehicleConfig{}), log);
  };
  o.make_perceiver = [&] {
    return std::make_unique<FreezablePerceiver>(MakePerceiver(o.perception), &faults);
  };
  o.make_video = [&] {
    VideoSourceOptions vo;
    vo.realtime = true;
    return std::make_unique<FaultyVideo>(OpenVideoSource(video, vo), &faults);
  };

  double t_fault = -1;
  std::thread injector([&] {
    if (!log->WaitFor([&] { return log->setpoints >= 45; }, 10)) return;
    t_fault = MonotonicSeconds();
    inject(&ap, &faults);
    // Release after `lasts` more commands (or 3 s: a stop sends none).
    const size_t n = [&] {
      std::lock_guard<std::mutex> lock(log->mu);
      return log->entries.size();
    }();
    log->WaitFor([&] { return log->entries.size() > n + lasts; }, 3);
    if (release) release(&ap, &faults);
  });
  Outcome out;
  try {
    out.summary = RunFly(o);
  } catch (const Error& e) {
    out.error = e.what();
  }
  injector.join();
  ap_stop = true;
  ap_thread.join();

  // The supervisor's first action after the fault, from failsafe.log.
  double t_action = -1;
  std::istringstream in(ReadFile(o.out_dir + "/failsafe.log"));
  for (std::string line; std::getline(in, line);) {
    double t;
    char act[32], prev[32], cause[64];
    if (std::sscanf(line.c_str(), "%lf action %31[a-z]<-%31[a-z] cause=%63s", &t, act, prev,
                    cause) == 4 &&
        t >= t_fault - 1e-3 && std::string(act) != "continue") {
      out.action = act;
      out.cause = cause;
      t_action = t;
      break;
    }
  }
  std::lock_guard<std::mutex> lock(log->mu);
  double t_stop = -1, t_mode_lost = -1;
  for (const SentLog::Entry& e : log->entries) {
    if (e.kind == SentLog::kModeLost && e.t >= t_fault && t_mode_lost < 0) t_mode_lost = e.t;
    if (t_action < 0 || e.t < t_action - 1e-3) continue;
    const bool hit = (out.action == "hold" && e.kind == SentLog::kSetpoint && e.cmd.IsZero()) ||
                     (out.action == "return" && e.kind == SentLog::kReturn) ||
                     (out.action == "land" && e.kind == SentLog::kLand) ||
                     (out.action == "yield" && e.kind == SentLog::kStop);
    if (hit && out.react_s < 0) {
      out.react_s = e.t - t_fault;
      if (e.kind == SentLog::kStop) t_stop = e.t;
    }
    if (t_stop >= 0 && e.kind == SentLog::kSetpoint && e.t > t_stop) ++out.setpoints_after_stop;
  }
  if (t_stop >= 0 && t_mode_lost >= 0) out.seen_to_stop_s = t_stop - t_mode_lost;
  if (std::filesystem::exists(o.out_dir + "/fly_summary.json")) {
    out.summary_json = ReadFile(o.out_dir + "/fly_summary.json");
  }
  std::filesystem::remove_all(dir);
  std::printf("FAULT_MATRIX|%s|%s|%s|%.0f ms|%.0f ms\n", name.c_str(), out.action.c_str(),
              out.cause.c_str(), 1000 * out.react_s, 1000 * out.seen_to_stop_s);
  return out;
}

TEST(FaultMatrix, StalePerceptionHolds) {
  const Outcome o = Fly(
      "stale_perception", [](SimAutopilot*, Faults* f) { f->Set(&f->freeze_perception, true); },
      [](SimAutopilot*, Faults* f) { f->Set(&f->freeze_perception, false); });
  EXPECT_EQ(o.action, "hold");
  EXPECT_EQ(o.cause, "stale_perception");
  EXPECT_GT(o.react_s, 0.3);
  EXPECT_LT(o.react_s, 0.5 + 0.1);  // the timeout plus ~ one control period
  EXPECT_NE(o.summary.failsafe.find("stale_perception"), std::string::npos);
}

TEST(FaultMatrix, LostHeartbeatHolds) {
  const Outcome o =
      Fly("lost_heartbeat", [](SimAutopilot* ap, Faults*) { ap->set_transmitting(false); });
  // A dead radio also stops the position: whichever times out first holds.
  EXPECT_EQ(o.action, "hold");
  EXPECT_TRUE(o.cause == "lost_heartbeat" || o.cause == "lost_position") << o.cause;
  EXPECT_NE(o.summary.failsafe.find("lost_heartbeat"), std::string::npos) << o.summary.failsafe;
  EXPECT_LT(o.react_s, 1.5 + 0.1);  // the last heartbeat came up to 1 s before the kill
}

TEST(FaultMatrix, VideoErrorHoldsAndNeverEndsTheProcess) {
  const Outcome o = Fly(
      "video_error", [](SimAutopilot*, Faults* f) { f->video_throws = true; },
      [](SimAutopilot*, Faults* f) { f->video_throws = false; });
  EXPECT_EQ(o.action, "hold");
  EXPECT_EQ(o.cause, "video_error");
  EXPECT_LT(o.react_s, 0.15);
  EXPECT_GT(o.summary.video_errors, 0);
  EXPECT_TRUE(o.error.empty()) << o.error;
}

TEST(FaultMatrix, VideoStallHolds) {
  const Outcome o = Fly(
      "video_stall", [](SimAutopilot*, Faults* f) { f->Set(&f->video_stalls, true); },
      [](SimAutopilot*, Faults* f) { f->Set(&f->video_stalls, false); }, 60);
  EXPECT_EQ(o.action, "hold");
  EXPECT_LT(o.react_s, 0.5 + 0.1);  // no frames: perception goes stale first
  EXPECT_NE(o.summary.failsafe.find("video_stall"), std::string::npos) << o.summary.failsafe;
}

TEST(FaultMatrix, BatteryLowReturns) {
  const Outcome o = Fly("battery_low", [](SimAutopilot* ap, Faults*) {
    ap->InjectFault([](sim::World* w) { w->mutable_drone().battery = 0.15; });
  });
  EXPECT_EQ(o.action, "return");
  EXPECT_EQ(o.cause, "battery_low");
  EXPECT_LT(o.react_s, 0.6 + 0.1);  // SYS_STATUS comes at 2 Hz
  EXPECT_EQ(o.summary.end_reason, "failsafe_return");
}

TEST(FaultMatrix, BatteryCriticalLands) {
  const Outcome o = Fly("battery_critical", [](SimAutopilot* ap, Faults*) {
    ap->InjectFault([](sim::World* w) { w->mutable_drone().battery = 0.05; });
  });
  EXPECT_EQ(o.action, "land");
  EXPECT_EQ(o.cause, "battery_critical");
  EXPECT_EQ(o.summary.end_reason, "failsafe_land");
}

TEST(FaultMatrix, GeofenceBreachReturns) {
  const Outcome o = Fly("geofence", [](SimAutopilot* ap, Faults*) {
    ap->InjectFault([](sim::World* w) { w->mutable_drone().pos.x() = 320; });
  });
  EXPECT_EQ(o.action, "return");
  EXPECT_EQ(o.cause, "geofence");
  EXPECT_LT(o.react_s, 0.3);
}

TEST(FaultMatrix, OperatorAbortHolds) {
  const Outcome o = Fly(
      "operator_abort", [](SimAutopilot*, Faults* f) { f->abort = true; },
      [](SimAutopilot*, Faults* f) { f->abort = false; });
  EXPECT_EQ(o.action, "hold");
  EXPECT_EQ(o.cause, "operator_abort");
  EXPECT_LT(o.react_s, 2.0 / 30 + 0.02);  // within a control period
}

TEST(FaultMatrix, PilotTakeoverStopsCommanding) {
  const Outcome o =
      Fly("pilot_takeover", [](SimAutopilot* ap, Faults*) { ap->SimulatePilotTakeover(); });
  EXPECT_EQ(o.action, "yield");
  EXPECT_EQ(o.cause, "pilot_takeover");
  EXPECT_LT(o.react_s, 1.0 + 0.1);  // the next heartbeat (1 Hz) reports the switch
  EXPECT_GE(o.seen_to_stop_s, 0);
  EXPECT_LE(o.seen_to_stop_s, 1.0 / 30 + 0.01);  // then within one control period
  EXPECT_EQ(o.setpoints_after_stop, 0);
}

TEST(FaultMatrix, LostPositionHolds) {
  const Outcome o = Fly(
      "lost_position", [](SimAutopilot* ap, Faults*) { ap->set_position_valid(false); },
      [](SimAutopilot* ap, Faults*) { ap->set_position_valid(true); }, 60);
  EXPECT_EQ(o.action, "hold");
  EXPECT_EQ(o.cause, "lost_position");
  EXPECT_LT(o.react_s, 1.0 + 0.15);  // vehicle.position_timeout_s
}

TEST(FaultMatrix, ControlLoopErrorHoversAndWritesTheSummary) {
  const Outcome o = Fly("control_error", [](SimAutopilot*, Faults* f) { f->throw_in_loop = true; });
  EXPECT_NE(o.error.find("control loop: events.csv: No space left on device"), std::string::npos)
      << o.error;
  EXPECT_EQ(o.action, "hold");
  EXPECT_EQ(o.cause, "control_error");
  EXPECT_LT(o.react_s, 0.1);
}

TEST(FaultMatrix, AModelThatThrowsEndsWithASummaryAndOneLineNamingIt) {
  const Outcome o =
      Fly("model_throws", [](SimAutopilot*, Faults* f) { f->perception_throws = true; });
  EXPECT_NE(o.error.find("perception: "), std::string::npos) << o.error;
  EXPECT_NE(o.error.find("red_blob.torchscript: The following operation failed"), std::string::npos)
      << o.error;
  EXPECT_EQ(o.error.find('\n'), std::string::npos) << o.error;
  ASSERT_FALSE(o.summary_json.empty());
  EXPECT_EQ(Json::parse(o.summary_json).at("end_reason"), "perception_error");
}

}  // namespace
}  // namespace doac
