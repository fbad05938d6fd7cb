#include "eval/sim_mission.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "eval/montecarlo.h"
#include "eval/report.h"
#include "media/capture_writer.h"
#include "sim/scenario.h"

namespace doac {
namespace {

// A trivial controller: turns slowly and keeps any lateral, big-enough box,
// at most `max_captures` times.
class GrabLateral : public Controller {
 public:
  explicit GrabLateral(int max_captures) : left_(max_captures) {}
  ControlOutput Step(const FrameInput& f) override {
    ControlOutput out;
    out.cmd.yaw_rate = 0.2f;
    out.state = MissionState::kOrient;
    for (const Detection& d : f.detections) {
      if (left_ > 0 && d.pose && IsLateral(ArgMax(*d.pose)) && d.box.min_side() > 150) {
        CaptureDecision c;
        c.reason = "test";
        c.box = d.box;
        c.pose = ArgMax(*d.pose);
        c.frame_idx = f.frame_idx;
        out.capture = c;
        --left_;
        break;
      }
    }
    return out;
  }
  bool Done() const override { return false; }
  std::string Name() const override { return "grab"; }

 private:
  int left_;
};

Json Config(double duration) {
  // Close to one zebra, low, criterion lowered so a crude controller can succeed.
  return SimMissionConfig(
      Json::object(), sim::LoadScenario("single"),
      {"sim.duration_s=" + std::to_string(duration), "sim.drone.start_distance_m=16",
       "sim.drone.start_alt_m=9", "sim.usable.min_box_w_px=150", "sim.usable.min_box_h_px=150"});
}

TEST(SimMission, TrivialControllerCapturesAndTruthJudges) {
  int usable = 0, captures = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const SimEpisodeResult r = RunSimEpisode({Config(40), "grab", seed, ""},
                                             [] { return std::make_unique<GrabLateral>(50); });
    EXPECT_NEAR(r.metrics.sim_seconds, 40, 0.05);
    EXPECT_EQ(r.metrics.frames, 1200);
    captures += r.metrics.captures;
    usable += r.metrics.usable_captures;
    for (const SimCapture& c : r.captures) {
      if (c.usable) {
        EXPECT_TRUE(IsLateral(c.true_pose));
        EXPECT_GE(c.true_box.min_side(), 150);
      }
    }
  }
  EXPECT_GT(captures, 0);
  EXPECT_GT(usable, 0);
  EXPECT_LT(usable, captures);  // the pose model errs; truth catches it
}

TEST(SimMission, DeterministicPerSeedAndJobsDoNotMatter) {
  auto run = [](uint64_t seed) {
    return RunSimEpisode({Config(20), "grab", seed, ""},
                         [] { return std::make_unique<GrabLateral>(50); })
        .metrics;
  };
  const SimEpisodeMetrics a = run(3), b = run(3);
  EXPECT_EQ(a.captures, b.captures);
  EXPECT_EQ(a.usable_captures, b.usable_captures);
  EXPECT_EQ(a.distance_flown_m, b.distance_flown_m);
  EXPECT_EQ(a.min_distance_m, b.min_distance_m);
  // Real controllers through the Monte Carlo runner: 1 job == 2 jobs.
  const Json cfg =
      SimMissionConfig(Json::object(), sim::LoadScenario("herd"), {"sim.duration_s=15"});
  const auto one = RunMonteCarlo(cfg, "hover", 10, 4, 1);
  const auto two = RunMonteCarlo(cfg, "hover", 10, 4, 2);
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].seed, 10 + i);
    EXPECT_EQ(one[i].captures, two[i].captures);
    EXPECT_EQ(one[i].distance_flown_m, two[i].distance_flown_m);
    EXPECT_EQ(one[i].min_distance_m, two[i].min_distance_m);
  }
}

// The on-board appearance check in the simulator: its questions are
// rendered and matched off the loop thread, yet a run repeats exactly (each
// verdict arrives sim.appearance_latency_s after its question), and the
// roster's individuals are counted.
TEST(SimMission, TheAppearanceCheckRepeatsAndCountsTheRoster) {
  const Json on = SimMissionConfig(Json::object(), sim::LoadScenario("herd"),
                                   {"sim.duration_s=240", "mission.appearance.enabled=true"});
  const auto a = RunMonteCarlo(on, "orbit", 1, 1, 1), b = RunMonteCarlo(on, "orbit", 1, 1, 1);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_GT(a[0].appearance_questions, 0);
  EXPECT_GT(a[0].roster_individuals, 0);
  EXPECT_EQ(a[0].appearance_questions, b[0].appearance_questions);
  EXPECT_EQ(a[0].appearance_verdicts, b[0].appearance_verdicts);
  EXPECT_EQ(a[0].roster_individuals, b[0].roster_individuals);
  EXPECT_EQ(a[0].captures, b[0].captures);
  EXPECT_EQ(a[0].distance_flown_m, b[0].distance_flown_m);
  // Off (the default): nothing asked; the roster is still counted.
  const Json off =
      SimMissionConfig(Json::object(), sim::LoadScenario("herd"), {"sim.duration_s=240"});
  const auto c = RunMonteCarlo(off, "orbit", 1, 1, 1);
  EXPECT_EQ(c[0].appearance_questions, 0);
  EXPECT_GT(c[0].roster_individuals, 0);
  const Json j = AggregateJson(Aggregate(c));
  EXPECT_DOUBLE_EQ(j["roster_individuals_per_flight"].get<double>(), c[0].roster_individuals);
}

TEST(SimMission, WritesCapturesLogTrajectoryAndReport) {
  const std::string dir = std::string(DOAC_BINARY_DIR) + "/sim_mission_test_out";
  std::filesystem::remove_all(dir);
  SimEpisodeResult r;
  for (uint64_t seed = 1; seed <= 6 && r.captures.empty(); ++seed) {
    std::filesystem::remove_all(dir);
    r = RunSimEpisode({Config(20), "grab", seed, dir},
                      [] { return std::make_unique<GrabLateral>(1); });
  }
  ASSERT_EQ(r.captures.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(dir + "/events.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/captures_truth.csv"));
  const std::string log = ReadFile(dir + "/events.csv");
  EXPECT_GT(std::count(log.begin(), log.end(), '\n'), 500);
  int jpgs = 0;
  std::string frame;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/captures")) {
    const std::string p = e.path().string();
    if (p.size() > 4 && p.substr(p.size() - 4) == ".jpg" && p.find("_crop") == std::string::npos) {
      frame = p;
      ++jpgs;
    }
  }
  ASSERT_EQ(jpgs, 1);
  const ExifInfo exif = ReadExif(frame);
  ASSERT_TRUE(exif.has_gps);
  EXPECT_NEAR(exif.lat_deg, 0.29, 0.01);  // near the Mpala origin
  EXPECT_NEAR(exif.lon_deg, 36.90, 0.01);
  SimReportInput in;
  in.scenario = "single";
  in.rows = {Aggregate({r.metrics})};
  in.shown = &r;
  in.has_trajectory = true;
  WriteSimReport(dir, in);
  const std::string md = ReadFile(dir + "/report.md");
  EXPECT_NE(md.find("usable/min"), std::string::npos);
  EXPECT_NE(md.find("trajectory.png"), std::string::npos);
  EXPECT_NE(ReadFile(dir + "/report.html").find("<table>"), std::string::npos);
}

// Keeps (and so renders) the first detection every 20 frames, 3 times.
class GrabAny : public Controller {
 public:
  ControlOutput Step(const FrameInput& f) override {
    ControlOutput out;
    out.cmd.yaw_rate = 0.3f;
    out.cmd.forward = 1.0f;
    if (left_ > 0 && f.frame_idx % 20 == 0 && !f.detections.empty()) {
      CaptureDecision c;
      c.reason = "test";
      c.box = f.detections[0].box;
      c.frame_idx = f.frame_idx;
      out.capture = c;
      --left_;
    }
    return out;
  }
  bool Done() const override { return false; }
  std::string Name() const override { return "grab_any"; }

 private:
  int left_ = 3;
};

// `doac sim --scenario herd --policy orbit --seed 77123` used to abort in
// the renderer. Every scenario, several seeds, outputs on: every mission
// writes its pictures. The zoom lens's focal length on a small frame keeps
// it fast.
TEST(SimMission, EveryScenarioWithOutputsOnWritesItsPictures) {
  const std::string root = ::testing::TempDir() + "/doac_sim_outputs_" + std::to_string(::getpid());
  int captures = 0;
  for (const std::string& name : sim::BuiltinScenarioNames()) {
    const Json cfg = SimMissionConfig(
        Json::object(), sim::LoadScenario(name),
        {"sim.duration_s=5", "camera.width=1280", "camera.height=720", "camera.hfov_deg=10"});
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      const std::string dir = root + "/" + name + std::to_string(seed);
      const SimEpisodeResult r =
          RunSimEpisode({cfg, "grab_any", seed, dir}, [] { return std::make_unique<GrabAny>(); });
      EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory.png")) << name << seed;
      captures += r.metrics.captures;
    }
  }
  const Json herd =
      SimMissionConfig(Json::object(), sim::LoadScenario("herd"), {"sim.duration_s=100"});
  EXPECT_NO_THROW(RunSimEpisode({herd, "orbit", 77123, root + "/herd77123"}));
  EXPECT_GT(captures, 20);  // the view renderer ran on real mission geometry
  std::filesystem::remove_all(root);
}

TEST(MonteCarlo, AggregateRates) {
  SimEpisodeMetrics a, b;
  a.policy = b.policy = "x";
  a.sim_seconds = b.sim_seconds = 60;
  a.captures = 4, a.usable_captures = 2, a.distinct_usable = 1, a.time_to_first_usable_s = 10;
  b.captures = 0, b.min_distance_m = 7, a.min_distance_m = 12;
  const SimAggregate g = Aggregate({a, b});
  EXPECT_DOUBLE_EQ(g.usable_captures_per_min, 1.0);
  EXPECT_DOUBLE_EQ(g.distinct_usable_per_min, 0.5);
  EXPECT_DOUBLE_EQ(g.capture_precision, 0.5);
  EXPECT_DOUBLE_EQ(g.time_to_first_usable_s, 10);
  EXPECT_DOUBLE_EQ(g.min_distance_m, 7);
  const Json j = AggregateJson(g);
  for (const char* k :
       {"usable_captures_per_min", "distinct_usable_per_min", "capture_precision",
        "time_to_first_usable_s", "min_distance_m", "flight_responses", "standoff_violations",
        "geofence_violations", "sim_seconds", "wall_seconds"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_TRUE(AggregateJson(Aggregate({b})).at("capture_precision").is_null());
}

}  // namespace
}  // namespace doac
