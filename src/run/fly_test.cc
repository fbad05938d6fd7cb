// The live pipeline end to end: a video file played in real time, a real
// TorchScript detector, the MAVLink vehicle flying the simulated autopilot
// over loopback UDP.
#include "run/fly.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "media/video_source.h"
#include "perception/fixture_models.h"
#include "run/live_source.h"
#include "sim/world.h"
#include "simlink/sim_autopilot.h"
#include "vehicle/mavlink_vehicle.h"

namespace doac {
namespace {

// Per process: ctest runs each test as its own process, in parallel.
const std::string kDir = ::testing::TempDir() + "/doac_fly_" + std::to_string(::getpid());

// A short video of a red "animal" growing on green ground.
std::string TestVideo(int frames) {
  const std::string path = kDir + "/red_blob.avi";
  MakeDirs(kDir);
  cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(640, 360));
  EXPECT_TRUE(w.isOpened());
  for (int i = 0; i < frames; ++i) {
    cv::Mat f(360, 640, CV_8UC3, cv::Scalar(40, 140, 60));
    const int s = 40 + i;
    cv::rectangle(f, cv::Rect(320 - s / 2, 180 - s / 3, s, 2 * s / 3), cv::Scalar(20, 20, 230),
                  cv::FILLED);
    w.write(f);
  }
  return path;
}

std::string TestDetector() {
  const std::string path = kDir + "/red_blob_detector.torchscript";
  WriteRedBlobDetector(path, {"zebra"}, 320);
  return path;
}

class Autopilot {
 public:
  Autopilot() : world_(sim::WorldConfig{}, 1) {
    ap_ = std::make_unique<SimAutopilot>(&world_, "udp://:0", SimAutopilotConfig{});
    thread_ = std::thread([this] { ap_->Run(stop_, 100); });
  }
  ~Autopilot() {
    stop_ = true;
    thread_.join();
  }
  std::unique_ptr<Vehicle> Connect() {
    return std::make_unique<MavlinkVehicle>("udp://127.0.0.1:" + std::to_string(ap_->port()),
                                            MavlinkVehicleConfig{});
  }
  SimAutopilot& ap() { return *ap_; }

 private:
  sim::World world_;
  std::unique_ptr<SimAutopilot> ap_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

FlyOptions Options(Autopilot* ap, const std::string& out) {
  FlyOptions o;
  o.video = TestVideo(60);
  o.perception.detector_path = TestDetector();
  o.perception.threads = 1;
  o.profile = "orbit";
  o.out_dir = kDir + "/" + out;
  o.takeoff_alt_m = 5;  // hand-over: stream, OFFBOARD, arm
  o.make_vehicle = [ap] { return ap->Connect(); };
  return o;
}

TEST(Fly, PipelineFliesTheVideoAndLogsLatency) {
  Autopilot ap;
  const FlyOptions o = Options(&ap, "basic");
  const FlySummary s = RunFly(o);
  EXPECT_EQ(s.end_reason, "video_end");
  EXPECT_GT(s.frames_in, 50);
  EXPECT_GT(s.frames_processed, 10);
  EXPECT_GE(s.frames_in, s.frames_processed);
  EXPECT_GT(s.latency_p50_ms, 0);
  EXPECT_GE(s.latency_p99_ms, s.latency_p50_ms);
  EXPECT_GT(ap.ap().setpoints_received(), 20u);
  EXPECT_TRUE(ap.ap().in_control_mode());
  // Shutdown leaves the aircraft hovering.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(ap.ap().last_setpoint().IsZero());
  const std::string events = ReadFile(o.out_dir + "/events.csv");
  EXPECT_NE(events.find("latency_ms"), std::string::npos);
  const std::string lat = ReadFile(o.out_dir + "/latency.csv");
  EXPECT_GT(std::count(lat.begin(), lat.end(), '\n'), 10);
  const Json sum = Json::parse(ReadFile(o.out_dir + "/fly_summary.json"));
  EXPECT_EQ(sum["frames_processed"].get<int64_t>(), s.frames_processed);
  // The defaults: pipelined perception, predictions between frames.
  EXPECT_EQ(sum["perception"].get<std::string>(), "split");
  EXPECT_TRUE(sum["predict"].get<bool>());
  EXPECT_EQ(sum["decisions"].get<int64_t>(), s.decisions);
  EXPECT_GT(s.decisions, 0);
  EXPECT_GT(s.decisions_per_s, 0);
  EXPECT_GE(s.perception_age_p99_ms, s.perception_age_p50_ms);
  EXPECT_GT(s.perception_age_p50_ms, 0);
}

TEST(Fly, SerialPerceptionWithoutPredictionDecidesOnPerceivedFramesOnly) {
  Autopilot ap;
  FlyOptions o = Options(&ap, "serial");
  o.pipelined = false;
  o.predict = false;
  const FlySummary s = RunFly(o);
  EXPECT_EQ(s.end_reason, "video_end");
  EXPECT_EQ(s.perception, "serial");
  EXPECT_EQ(s.predicted_decisions, 0);
  EXPECT_LE(s.decisions, s.frames_processed);
  EXPECT_GT(s.decisions, 10);
}

// A perceiver that takes longer than the watchdog allows.
class SlowPerceiver : public Perceiver {
 public:
  std::vector<Detection> Process(const cv::Mat&) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(900));
    Detection d;
    d.box = {100, 100, 200, 180};
    d.conf = 0.9f;
    return {d};
  }
  const std::vector<std::string>& DetClasses() const override { return names_; }
  bool HasPose() const override { return false; }

 private:
  std::vector<std::string> names_{"zebra"};
};

// The vehicle moves while perception works: each frame processed moves it
// 1000 "degrees" of latitude. A frame must carry the telemetry of its
// arrival, never that of the moment its command goes out.
class MovingVehiclePerceiver : public Perceiver {
 public:
  explicit MovingVehiclePerceiver(std::atomic<int64_t>* pos) : pos_(pos) {}
  std::vector<Detection> Process(const cv::Mat&) override {
    *pos_ += 1000;
    return {};
  }
  const std::vector<std::string>& DetClasses() const override { return names_; }
  bool HasPose() const override { return false; }

 private:
  std::atomic<int64_t>* pos_;
  std::vector<std::string> names_{"zebra"};
};

TEST(Fly, LiveFramesCarryTheTelemetryOfTheirArrival) {
  std::atomic<int64_t> pos{0};
  auto telemetry = [&pos] {
    Telemetry t;
    t.has_gps = true;
    t.lat_deg = static_cast<double>(pos.load());
    return t;
  };
  LiveSource src(OpenVideoSource(TestVideo(30)), std::make_unique<MovingVehiclePerceiver>(&pos),
                 telemetry, LiveSourceConfig{});
  int seen = 0;
  std::optional<Observation> obs;
  while (src.Next(&obs)) {
    if (!obs) continue;
    ++seen;
    ASSERT_TRUE(obs->frame.telemetry);
    // Perception of this very frame moved the vehicle after the stamp.
    EXPECT_LE(obs->frame.telemetry->lat_deg, telemetry().lat_deg - 1000) << seen;
    EXPECT_FALSE(obs->image.empty());
    EXPECT_FALSE(src.ImageOf(obs->frame.frame_idx).empty());
  }
  EXPECT_GT(seen, 0);
}

TEST(Fly, StalePerceptionWatchdogHovers) {
  Autopilot ap;
  FlyOptions o = Options(&ap, "stale");
  o.make_perceiver = [] { return std::make_unique<SlowPerceiver>(); };
  o.max_seconds = 2.5;
  const FlySummary s = RunFly(o);
  // The failsafe supervisor holds, and says why.
  EXPECT_NE(s.failsafe.find("stale_perception"), std::string::npos) << s.failsafe;
  EXPECT_NE(s.failsafe.find("hold"), std::string::npos) << s.failsafe;
  EXPECT_GT(s.hover_commands, 10);
  EXPECT_GT(s.frames_dropped, 10);  // capture kept running: newest frame only
  const std::string log = ReadFile(o.out_dir + "/failsafe.log");
  EXPECT_NE(log.find("action hold<-continue cause=stale_perception"), std::string::npos) << log;
}

TEST(Fly, SignalStopsCleanly) {
  Autopilot ap;
  FlyOptions o = Options(&ap, "signal");
  std::atomic<bool> stop{false};
  o.stop = &stop;
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    stop = true;
  });
  const FlySummary s = RunFly(o);
  t.join();
  EXPECT_EQ(s.end_reason, "signal");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(ap.ap().last_setpoint().IsZero());
  EXPECT_NO_THROW(Json::parse(ReadFile(o.out_dir + "/fly_summary.json")));
}

// A signal before the climb is done: hover, a clean end, and the summary
// written like after any other end.
TEST(Fly, SignalDuringTakeoffWritesTheSummary) {
  Autopilot ap;
  FlyOptions o = Options(&ap, "signal_takeoff");
  o.takeoff_alt_m = 20;
  std::atomic<bool> stop{true};  // SIGINT as the take-off begins
  o.stop = &stop;
  const FlySummary s = RunFly(o);
  EXPECT_EQ(s.end_reason, "takeoff_stopped");
  const Json j = Json::parse(ReadFile(o.out_dir + "/fly_summary.json"));
  EXPECT_EQ(j["end_reason"], "takeoff_stopped");
  EXPECT_EQ(j["error"], "");
}

TEST(Fly, AbortHoversAndPausesTheMission) {
  Autopilot ap;
  FlyOptions o = Options(&ap, "abort");
  std::atomic<bool> abort{true};
  o.abort = &abort;
  o.max_seconds = 1.5;
  const FlySummary s = RunFly(o);
  EXPECT_EQ(s.hover_commands, s.commands);
  EXPECT_NE(s.failsafe.find("operator_abort"), std::string::npos) << s.failsafe;
  // Paused: the controller saw no frame, so events.csv holds only its header.
  const std::string events = ReadFile(o.out_dir + "/events.csv");
  EXPECT_EQ(std::count(events.begin(), events.end(), '\n'), 1);
}

// The message names what is wrong, so each check fails for its own reason.
std::string ErrorOf(const FlyOptions& o) {
  try {
    RunFly(o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Fly, BadInputIsAnError) {
  FlyOptions o;
  o.video = kDir + "/missing.mp4";
  o.perception.detector_path = TestDetector();
  o.out_dir = kDir + "/bad";
  EXPECT_NE(ErrorOf(o).find("missing.mp4"), std::string::npos) << ErrorOf(o);
  // Everything else valid: only the rate is wrong.
  Autopilot ap;
  FlyOptions r = Options(&ap, "bad_rate");
  for (double hz : {1.0, 500.0}) {
    r.control_hz = hz;
    EXPECT_NE(ErrorOf(r).find("--rate"), std::string::npos) << hz << ": " << ErrorOf(r);
  }
  r.control_hz = 30;
  r.profile = "nonsense";
  EXPECT_NE(ErrorOf(r).find("nonsense"), std::string::npos) << ErrorOf(r);
}

TEST(Fly, Percentiles) {
  EXPECT_DOUBLE_EQ(LatencyPercentile({}, 50), -1);
  EXPECT_DOUBLE_EQ(LatencyPercentile({3, 1, 2}, 50), 2);
  EXPECT_DOUBLE_EQ(LatencyPercentile({0, 10}, 99), 9.9);
}

}  // namespace
}  // namespace doac
