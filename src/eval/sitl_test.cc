// Software in the loop over real loopback UDP MAVLink.
#include "eval/sitl.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/atomic_file.h"
#include "sim/scenario.h"

namespace doac {
namespace {

// One zebra, close and low, a compressed scenario so a test mission is short.
Json SingleZebra(double seconds) {
  return SimMissionConfig(
      Json::object(), sim::LoadScenario("single"),
      {"sim.duration_s=" + std::to_string(seconds), "sim.drone.start_distance_m=16",
       "sim.drone.start_alt_m=9", "camera.hfov_deg=69", "sim.usable.min_box_w_px=150",
       "sim.usable.min_box_h_px=150"});
}

// Turns slowly and keeps a lateral, big-enough box (a few times): the
// mission logic is not under test here, the link is.
class GrabLateral : public Controller {
 public:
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
  int left_ = 3;
};

TEST(Sitl, Px4MissionOverMavlinkCapturesUsableImages) {
  int usable = 0;
  for (uint64_t seed = 1; seed <= 8 && usable == 0; ++seed) {
    SitlLinkStats ls;
    const SimEpisodeResult r = RunSitlMission({SingleZebra(40), "grab", seed, ""}, {}, &ls,
                                              [] { return std::make_unique<GrabLateral>(); });
    usable += r.metrics.usable_captures;
    EXPECT_GT(r.metrics.frames, 100);
    // Every capture triggered the camera over MAVLink.
    EXPECT_EQ(ls.camera_triggers, r.metrics.captures);
    // Every frame's setpoint crossed the socket (plus the background stream).
    EXPECT_GE(ls.setpoints_received, static_cast<uint64_t>(r.metrics.frames));
    EXPECT_EQ(ls.bad_crc, 0u);
    EXPECT_GT(ls.frames_received, 100u);
    EXPECT_EQ(ls.hover_frames, 0) << "watchdogs fired on a healthy link: " << ls.hover_reasons;
    EXPECT_EQ(ls.final_mode, "OFFBOARD");
  }
  EXPECT_GE(usable, 1);
}

TEST(Sitl, OrbitProfileFliesOverMavlink) {
  SitlLinkStats ls;
  const SimEpisodeResult r = RunSitlMission({SingleZebra(20), "orbit", 2, ""}, {}, &ls);
  EXPECT_GT(r.metrics.frames, 100);
  EXPECT_GT(r.metrics.distance_flown_m, 1.0);  // the orbit controller moved the drone
  // Every capture triggered the camera over MAVLink.
  EXPECT_EQ(ls.camera_triggers, r.metrics.captures);
  // Every frame's setpoint crossed the socket (plus the background stream).
  EXPECT_GE(ls.setpoints_received, static_cast<uint64_t>(r.metrics.frames));
  EXPECT_EQ(ls.bad_crc, 0u);
  EXPECT_GT(ls.frames_received, 100u);
  EXPECT_EQ(ls.hover_frames, 0) << "watchdogs fired on a healthy link: " << ls.hover_reasons;
  EXPECT_EQ(ls.final_mode, "OFFBOARD");
}

// The real mission: doac's orbit profile, on the default scenario camera,
// finds the flank over the link and keeps a picture that ground truth calls
// usable for re-identification.
TEST(Sitl, OrbitProfileCapturesUsableImagesOverMavlink) {
  const Json cfg =
      SimMissionConfig(Json::object(), sim::LoadScenario("single"), {"sim.duration_s=90"});
  int usable = 0;
  for (uint64_t seed = 1; seed <= 3 && usable == 0; ++seed) {
    SitlLinkStats ls;
    const SimEpisodeResult r = RunSitlMission({cfg, "orbit", seed, ""}, {}, &ls);
    usable += r.metrics.usable_captures;
    EXPECT_EQ(ls.camera_triggers, r.metrics.captures);
    EXPECT_EQ(r.metrics.standoff_violations, 0);
  }
  EXPECT_GE(usable, 1);
}

// Turns its back on the zebra, then reverses into it: the camera never sees
// the animal it closes in on, so the range estimate cannot stop the drone and
// ground truth must count the standoff violation, over MAVLink as in process.
class ReverseIntoAnimal : public Controller {
 public:
  ControlOutput Step(const FrameInput& f) override {
    ControlOutput out;
    out.state = MissionState::kOrient;
    if (f.t < M_PI / 0.5) {
      out.cmd.yaw_rate = 0.5f;
    } else {
      out.cmd.forward = -1.5f;
    }
    return out;
  }
  bool Done() const override { return false; }
  std::string Name() const override { return "reverse"; }
};

TEST(Sitl, CountsStandoffViolationsAsTheInProcessSimulatorDoes) {
  const Json cfg = SimMissionConfig(
      Json::object(), sim::LoadScenario("single"),
      {"sim.duration_s=22", "sim.drone.start_distance_m=16", "sim.drone.start_alt_m=6",
       "sim.species.zebra.flee_rate_per_s=0", "sim.behaviour.walk_rate_per_s=0"});
  auto make = [] { return std::make_unique<ReverseIntoAnimal>(); };
  const SimEpisodeResult sim = RunSimEpisode({cfg, "reverse", 1, ""}, make);
  const SimEpisodeResult sitl = RunSitlMission({cfg, "reverse", 1, ""}, {}, nullptr, make);
  for (const SimEpisodeResult* r : {&sim, &sitl}) {
    EXPECT_GE(r->metrics.standoff_violations, 1);
    // 3-D: the drone flies 6 m up, so it is never nearer than that.
    EXPECT_LT(r->metrics.min_distance_m, 10);
    EXPECT_GE(r->metrics.min_distance_m, 5.5);
  }
  EXPECT_NEAR(sitl.metrics.min_distance_m, sim.metrics.min_distance_m, 1.0);
}

// Flies straight at the zebra it sees. The safety layer must stop it on the
// range it estimates from the image and telemetry (no ground truth), in
// process and over MAVLink alike. The gimbal looks down 45 degrees so the
// zebra stays in view inside the standoff (at -30 degrees it leaves the
// frame's bottom edge 9.6 m away: the range estimate cannot see it then).
class Ram : public Controller {
 public:
  ControlOutput Step(const FrameInput&) override {
    ControlOutput out;
    out.cmd.forward = 2.0f;
    return out;
  }
  bool Done() const override { return false; }
  std::string Name() const override { return "ram"; }
};

TEST(Sitl, EstimatedRangeStopsARamInProcessAndOverMavlink) {
  const Json cfg = SimMissionConfig(
      Json::object(), sim::LoadScenario("single"),
      {"sim.duration_s=20", "sim.drone.start_distance_m=30", "sim.drone.start_alt_m=6",
       "sim.species.zebra.flee_rate_per_s=0", "sim.behaviour.walk_rate_per_s=0",
       "sim.drone.gust_sigma_mps=0", "vehicle.gimbal_pitch_deg=-45"});
  auto make = [] { return std::make_unique<Ram>(); };
  const SimEpisodeResult sim = RunSimEpisode({cfg, "ram", 1, ""}, make);
  const SimEpisodeResult sitl = RunSitlMission({cfg, "ram", 1, ""}, {}, nullptr, make);
  for (const SimEpisodeResult* r : {&sim, &sitl}) {
    EXPECT_TRUE(r->mission.flags_seen & kStandoff);
    // Unstopped it would pass 6 m over the zebra. The limiter acts once the
    // estimate is inside the standoff, so the drone's inertia (and three
    // frames of perception latency) carry it a little further in.
    EXPECT_GT(r->metrics.min_distance_m, 8.5);
    EXPECT_LE(r->metrics.standoff_violations, 1);
    EXPECT_GT(r->metrics.distance_flown_m, 10.0);  // it did fly until stopped
  }
}

std::string Scratch(const std::string& name) {
  const std::string dir =
      ::testing::TempDir() + "/doac_sitl_" + std::to_string(::getpid()) + "_" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

std::vector<std::vector<std::string>> EventRows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(ReadFile(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

// Telemetry crosses MAVLink as float32 and millimetres, so a command that
// depends on altitude differs in its last digits; decisions and boxes agree.
bool SameFrame(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) continue;
    char* end = nullptr;
    const double x = std::strtod(a[i].c_str(), &end), y = std::strtod(b[i].c_str(), &end);
    if (a[i].empty() || b[i].empty() || std::fabs(x - y) > 0.02 * (1 + std::fabs(x))) {
      return false;
    }
  }
  return true;
}

// The same seed, scenario and policy over MAVLink and in process: the same
// world, the same perception noise, the same decisions, the same files.
TEST(Sitl, MatchesTheInProcessSimulatorOnTheSameSeed) {
  const Json cfg =
      SimMissionConfig(Json::object(), sim::LoadScenario("herd"), {"sim.duration_s=30"});
  const std::string a = Scratch("inproc"), b = Scratch("mavlink");
  const SimEpisodeResult sim = RunSimEpisode({cfg, "orbit", 3, a});
  const SimEpisodeResult sitl = RunSitlMission({cfg, "orbit", 3, b});
  EXPECT_EQ(sitl.metrics.frames, sim.metrics.frames);
  EXPECT_EQ(sitl.metrics.captures, sim.metrics.captures);
  EXPECT_EQ(sitl.metrics.usable_captures, sim.metrics.usable_captures);
  EXPECT_NEAR(sitl.metrics.min_distance_m, sim.metrics.min_distance_m, 0.05);
  EXPECT_NEAR(sitl.metrics.sim_seconds, sim.metrics.sim_seconds, 1e-6);
  EXPECT_GT(sitl.metrics.cpu_seconds, 0);  // the real-time factor is not "0x"
  const auto ra = EventRows(a + "/events.csv"), rb = EventRows(b + "/events.csv");
  ASSERT_EQ(ra.size(), rb.size());
  size_t same = 0;
  for (size_t i = 0; i < ra.size(); ++i) same += SameFrame(ra[i], rb[i]);
  // The herd survey steers on GPS positions, which MAVLink carries
  // quantized (1e-7 degrees, cm/s): a few commands differ by more than the
  // 2 % SameFrame allows, while the mission (frames, captures) is the same.
  EXPECT_GE(same, ra.size() * 95 / 100) << "detections and decisions differ";
  for (const char* f : {"events.csv", "captures_truth.csv", "trajectory.png", "safety.csv"}) {
    EXPECT_EQ(std::filesystem::exists(a + "/" + f), std::filesystem::exists(b + "/" + f)) << f;
    EXPECT_TRUE(std::filesystem::exists(b + "/" + f)) << f;
  }
  EXPECT_EQ(ReadFile(a + "/captures_truth.csv").size() > 100,
            ReadFile(b + "/captures_truth.csv").size() > 100);
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST(Sitl, ArduPilotConventionsFlyToo) {
  SitlOptions o;
  o.autopilot = "ardupilot";
  SitlLinkStats ls;
  const SimEpisodeResult r = RunSitlMission({SingleZebra(8), "orbit", 2, ""}, o, &ls);
  EXPECT_GT(r.metrics.frames, 200);
  EXPECT_EQ(ls.final_mode, "GUIDED");
  EXPECT_GT(r.metrics.distance_flown_m, 1.0);  // the setpoints moved the drone
}

}  // namespace
}  // namespace doac
