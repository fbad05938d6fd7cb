// The herd survey: roster, opportunistic capture, planner, back-off.
#include <gtest/gtest.h>

#include <cmath>

#include "mission/herd_planner.h"
#include "mission/herd_roster.h"
#include "mission/orbit_controller.h"
#include "mission/range_estimate.h"
#include "mission/test_util.h"
#include "mission/tracked_scene.h"

namespace doac {
namespace {

using testing::BoxAt;
using testing::Det;
using testing::Frame;

// A drone standing still 12 m up, looking north, pitched down 30 degrees.
Telemetry StillDrone(double t) {
  Telemetry tel;
  tel.t = t;
  tel.has_gps = true;
  tel.lat_deg = 0.29;
  tel.lon_deg = 36.90;
  tel.alt_rel_m = 12;
  tel.has_local = true;  // velocities zero: the camera did not move
  tel.yaw_rad = 0;
  tel.gimbal_pitch_deg = -30;
  return tel;
}

FrameInput TelFrame(int64_t idx, std::vector<Detection> dets) {
  FrameInput f = Frame(idx, std::move(dets));
  f.telemetry = StillDrone(f.t);
  return f;
}

TEST(HerdRoster, KeepsAnIndividualAcrossATrackLoss) {
  const Json cfg = Json::object();
  TrackedScene scene(cfg);
  HerdRoster roster(RosterConfig{}, CameraFromConfig(cfg), PositionErrors{});
  const Detection zebra = Det(BoxAt(1920, 1500, 400, 250), Pose::kLeft);
  int64_t idx = 1;
  auto step = [&](std::vector<Detection> dets) {
    const FrameInput f = TelFrame(idx++, std::move(dets));
    scene.Update(f, Command());
    roster.Update(scene, f.t);
  };
  for (int i = 0; i < 20; ++i) step({zebra});
  ASSERT_EQ(roster.entries().size(), 1u);
  const int first_track = roster.entries()[0].track_ids[0];
  ASSERT_TRUE(roster.entries()[0].has_position);
  ASSERT_TRUE(roster.entries()[0].has_heading);
  roster.Captured(1, Pose::kLeft, 0.8, 0.5);
  // Hidden long enough for the tracker to drop the track.
  for (int i = 0; i < 60; ++i) step({});
  EXPECT_EQ(scene.Find(first_track), nullptr);
  EXPECT_FALSE(roster.entries()[0].track_id >= 0);
  // Back where it was: a new track, the same individual, its flank kept.
  for (int i = 0; i < 10; ++i) step({zebra});
  ASSERT_EQ(roster.entries().size(), 1u);
  const RosterEntry& r = roster.entries()[0];
  EXPECT_EQ(r.track_ids.size(), 2u);
  EXPECT_NE(r.track_ids[1], first_track);
  EXPECT_EQ(roster.IdOf(r.track_ids[1]), 1);
  EXPECT_TRUE(r.HasFlank(Pose::kLeft));
  // Another animal far from it is somebody else.
  for (int i = 0; i < 10; ++i) step({zebra, Det(BoxAt(500, 900, 300, 200), Pose::kRight)});
  EXPECT_EQ(roster.entries().size(), 2u);
  const Json j = roster.ToJson();
  ASSERT_EQ(j["individuals"].size(), 2u);
  EXPECT_EQ(j["individuals"][0]["flanks"]["left"]["frames"], 1);
  EXPECT_TRUE(j["individuals"][0]["position"].is_object());
}

TEST(HerdRoster, NoPositionWithoutTelemetry) {
  const Json cfg = Json::object();
  TrackedScene scene(cfg);
  HerdRoster roster(RosterConfig{}, CameraFromConfig(cfg), PositionErrors{});
  int64_t idx = 1;
  auto step = [&](std::vector<Detection> dets) {
    const FrameInput f = Frame(idx++, std::move(dets));
    scene.Update(f, Command());
    roster.Update(scene, f.t);
  };
  const Detection zebra = Det(BoxAt(1920, 1500, 400, 250), Pose::kLeft);
  for (int i = 0; i < 10; ++i) step({zebra});
  for (int i = 0; i < 60; ++i) step({});
  for (int i = 0; i < 10; ++i) step({zebra});
  // Without a ground position a re-found track cannot be tied: two entries.
  EXPECT_EQ(roster.entries().size(), 2u);
  EXPECT_FALSE(roster.entries()[0].has_position);
}

TEST(Opportunistic, ANonTargetAnimalIsCapturedWhenItQualifies) {
  // Two zebras side by side, both showing their left flank at capture size.
  // The larger is the target; the other must be captured too, marked as
  // not the target.
  OrbitController c(Json::object());
  const Detection big = Det(BoxAt(1000, 1080, 900, 700), Pose::kLeft);
  const Detection other = Det(BoxAt(2900, 1080, 800, 650), Pose::kLeft);
  int target_caps = 0, other_caps = 0, other_track = -1;
  for (int i = 1; i <= 40; ++i) {
    const ControlOutput o = c.Step(Frame(i, {big, other}));
    if (o.capture) {
      EXPECT_TRUE(o.capture->target);
      ++target_caps;
    }
    for (const CaptureDecision& d : o.also_captured) {
      EXPECT_FALSE(d.target);
      EXPECT_GE(d.individual, 1);
      EXPECT_EQ(d.pose, Pose::kLeft);
      EXPECT_NE(d.track_id, c.target_id());
      other_track = d.track_id;
      ++other_caps;
    }
  }
  EXPECT_GE(target_caps, 1);
  EXPECT_GE(other_caps, 1);
  // A burst per flank, like the target's: no more than flank_frames.
  EXPECT_LE(other_caps, 5);
  EXPECT_GE(other_track, 0);
}

TEST(Opportunistic, OverlappedAnimalsAreNotCaptured) {
  OrbitController c(Json::object());
  const Detection big = Det(BoxAt(1400, 1080, 1000, 700), Pose::kLeft);
  const Detection behind = Det(BoxAt(2100, 1080, 800, 650), Pose::kLeft);  // half covered
  int other_caps = 0;
  for (int i = 1; i <= 40; ++i) {
    const ControlOutput o = c.Step(Frame(i, {big, behind}));
    other_caps += static_cast<int>(o.also_captured.size());
  }
  EXPECT_EQ(other_caps, 0);
}

// A known herd in a row west to east, all heading east.
struct Herd {
  HerdRoster roster{RosterConfig{}, CameraConfig{}, PositionErrors{}};
  SpeciesProfile zebra;
  Herd() {
    zebra.name = "zebra";
    zebra.flight_initiation_m = 20;
    zebra.flanks = {Pose::kLeft, Pose::kRight};
    for (int i = 0; i < 6; ++i) {
      RosterEntry e;
      e.has_position = e.has_heading = true;
      e.north_m = (i % 2) * 2.0;
      e.east_m = -12.5 + 5.0 * i;
      e.heading_rad = M_PI / 2;
      e.height_m = 1.4;
      roster.Insert(e);
    }
  }
  SpeciesOfEntry species() const {
    return [this](const RosterEntry&) -> const SpeciesProfile& { return zebra; };
  }
  static NeededFlanks needed() {
    return [](const RosterEntry&) { return std::vector<Pose>{Pose::kLeft}; };
  }
};

TEST(HerdPlanner, APlannedPathKeepsEveryAnimalOutsideItsFlightInitiationDistance) {
  Herd h;
  HerdConfig cfg;
  cfg.min_fid_share = 1.0;
  HerdPlanner p(cfg);
  // Low, south of the herd; every left flank is seen from the north.
  DronePose d{-60, 0, 8, 0};
  const std::optional<HerdPlan> plan = p.Plan(h.roster, h.species(), h.needed(), d, 0);
  ASSERT_TRUE(plan);
  EXPECT_GT(plan->north_m, 5);  // north of the herd
  EXPECT_GE(p.ClosestShare(h.roster, h.species(), plan->north_m, plan->east_m, plan->alt_m), 1.0);
  // Flying straight there at this height would cross the herd inside its FID.
  double straight = 1e9;
  for (double f = 0; f <= 1; f += 0.01) {
    straight = std::min(
        straight, p.ClosestShare(h.roster, h.species(), d.north_m + f * (plan->north_m - d.north_m),
                                 d.east_m + f * (plan->east_m - d.east_m), 8));
  }
  ASSERT_LT(straight, 0.6);
  // Fly the steering commands (a drone that does what it is told).
  double worst = 1e9;
  bool arrived = false;
  const double dt = 0.1;
  for (int i = 0; i < 3000 && !arrived; ++i) {
    Command c = p.Steer(*plan, h.roster, h.species(), d, 3.0);
    c.yaw_rate = std::clamp(c.yaw_rate, -0.5f, 0.5f);
    const double cy = std::cos(d.yaw_rad), sy = std::sin(d.yaw_rad);
    d.north_m += dt * (c.forward * cy - c.lateral * sy);
    d.east_m += dt * (c.forward * sy + c.lateral * cy);
    d.alt_m -= dt * c.vertical;
    d.yaw_rad += dt * c.yaw_rate;
    worst = std::min(worst, p.ClosestShare(h.roster, h.species(), d.north_m, d.east_m, d.alt_m));
    arrived = p.Arrived(*plan, d);
  }
  EXPECT_TRUE(arrived);
  EXPECT_GE(worst, 0.98);
}

TEST(HerdPlanner, PrefersAViewpointThatSeesMoreNeededFlanks) {
  // Two zebras side by side facing east (their left flanks seen from one
  // place north of them) and a lone one as far away on the other side.
  Herd h;
  HerdRoster roster{RosterConfig{}, CameraConfig{}, PositionErrors{}};
  auto add = [&](double n, double e) {
    RosterEntry r;
    r.has_position = r.has_heading = true;
    r.north_m = n;
    r.east_m = e;
    r.heading_rad = M_PI / 2;
    r.height_m = 1.4;
    return roster.Insert(r);
  };
  const int lone = add(0, -40);
  add(0, 40);
  add(2.5, 40.8);
  HerdPlanner p(HerdConfig{});
  const DronePose d{30, 0, 20, 0};
  const std::optional<HerdPlan> plan = p.Plan(roster, h.species(), h.needed(), d, 0);
  ASSERT_TRUE(plan);
  EXPECT_NE(plan->individual, lone);
  EXPECT_EQ(plan->also_sees, 1);
  // Alone, the lone zebra's viewpoint is as good as the pair's minus the
  // extra flank: the pair's wins on gain, not on distance.
  const std::optional<HerdPlan> alone =
      p.Rescore(HerdPlan{lone, Pose::kLeft}, roster, h.species(), h.needed(), d, 0);
  ASSERT_TRUE(alone);
  EXPECT_EQ(alone->also_sees, 0);
  EXPECT_GT(plan->gain, alone->gain);
}

// The drone flies the planner's commands exactly (a drone that does what
// it is told), dt seconds at a time.
void Fly(const Command& c, double dt, DronePose* d) {
  const double cy = std::cos(d->yaw_rad), sy = std::sin(d->yaw_rad);
  d->north_m += dt * (c.forward * cy - c.lateral * sy);
  d->east_m += dt * (c.forward * sy + c.lateral * cy);
  d->alt_m -= dt * c.vertical;
  d->yaw_rad += dt * std::clamp(c.yaw_rate, -0.5f, 0.5f);
}

TEST(HerdPlanner, WaitsOutsideEveryFidAndGoesInDownTheLineOfSightOnlyWhenTold) {
  Herd h;
  h.zebra.flight_initiation_m = 25;  // the simulator's zebra: a viewpoint is inside it
  HerdConfig cfg;                    // pounce on by default
  ASSERT_TRUE(cfg.pounce);
  HerdPlanner p(cfg);
  DronePose d{60, 0, 20, M_PI};  // north of the herd, high
  const std::optional<HerdPlan> plan = p.Plan(h.roster, h.species(), h.needed(), d, 0);
  ASSERT_TRUE(plan);
  // The watch point: on the viewpoint's line of sight, behind and above it,
  // outside every FID by watch_share; the viewpoint itself is inside it.
  const double un = std::cos(plan->look_rad), ue = std::sin(plan->look_rad);
  const double bn = plan->north_m - plan->watch_n, be = plan->east_m - plan->watch_e;
  EXPECT_GT(bn * un + be * ue, 1.0);               // behind the viewpoint
  EXPECT_LT(std::fabs(-bn * ue + be * un), 1e-6);  // on its line
  EXPECT_GT(plan->watch_alt, plan->alt_m);
  EXPECT_GE(p.ClosestShare(h.roster, h.species(), plan->watch_n, plan->watch_e, plan->watch_alt),
            cfg.watch_share - 1e-9);
  EXPECT_LT(p.ClosestShare(h.roster, h.species(), plan->north_m, plan->east_m, plan->alt_m),
            cfg.watch_share);
  // Not told to go in: it flies to the watch point and stays there, never
  // inside any FID.
  double worst = 1e9;
  bool watching = false;
  for (int i = 0; i < 3000 && !watching; ++i) {
    Fly(p.Steer(*plan, h.roster, h.species(), d, 3.0, false), 0.1, &d);
    worst = std::min(worst, p.ClosestShare(h.roster, h.species(), d.north_m, d.east_m, d.alt_m));
    watching = p.AtWatch(*plan, d);
  }
  ASSERT_TRUE(watching);
  EXPECT_GE(worst, 1.0);
  for (int i = 0; i < 100; ++i) Fly(p.Steer(*plan, h.roster, h.species(), d, 3.0, false), 0.1, &d);
  EXPECT_TRUE(p.AtWatch(*plan, d));
  EXPECT_FALSE(p.Arrived(*plan, d));
  // Told to go in: down the line of sight to the viewpoint, quickly.
  double off_line = 0;
  int steps = 0;
  for (; steps < 600 && !p.Arrived(*plan, d); ++steps) {
    Fly(p.Steer(*plan, h.roster, h.species(), d, 3.0, true), 0.1, &d);
    const double rn = d.north_m - plan->north_m, re = d.east_m - plan->east_m;
    off_line = std::max(off_line, std::fabs(-rn * ue + re * un));
  }
  EXPECT_TRUE(p.Arrived(*plan, d));
  EXPECT_LT(steps * 0.1, 10.0);
  EXPECT_LT(off_line, 1.0);
  // Called off: back up the line to the watch point.
  for (int i = 0; i < 300 && !p.AtWatch(*plan, d); ++i) {
    Fly(p.Steer(*plan, h.roster, h.species(), d, 3.0, false), 0.1, &d);
  }
  EXPECT_TRUE(p.AtWatch(*plan, d));
}

TEST(HerdPlanner, APairCompletingFlankIsWorthMore) {
  Herd h;
  HerdPlanner p(HerdConfig{});
  const DronePose d{60, 0, 20, M_PI};
  const HerdPlan one{1, Pose::kLeft};
  const std::optional<HerdPlan> before = p.Rescore(one, h.roster, h.species(), h.needed(), d, 0);
  ASSERT_TRUE(before);
  h.roster.Captured(1, Pose::kRight, 0.9, 0);
  const std::optional<HerdPlan> after = p.Rescore(one, h.roster, h.species(), h.needed(), d, 0);
  ASSERT_TRUE(after);
  EXPECT_NEAR(after->gain, (1 + HerdConfig{}.pair_bonus) * before->gain, 1e-9);
}

// Where a standing animal's box is in the frame of a drone `alt` m up,
// north of it by `dn` and west of it by `de` (camera north, pitched down 30
// degrees, the test config's camera).
Box StandingBox(double dn, double de, double alt, double f) {
  const double p = 30 * M_PI / 180;
  const double z = dn * std::cos(p) + alt * std::sin(p);
  const double feet_y = 1080 + f * (-dn * std::sin(p) + alt * std::cos(p)) / z;
  const double cx = 1920 + f * de / z;
  const double w = f * 2.5 / z, h = f * 1.4 / z;
  return Box{static_cast<float>(cx - w / 2), static_cast<float>(feet_y - h),
             static_cast<float>(cx + w / 2), static_cast<float>(feet_y)};
}

TEST(HerdBackOff, AFastFlightPastAStandingHerdTripsNothing) {
  // Recorded-video style: no ego-motion compensation, so in the image the
  // zebras sweep across the frame at more than 1 body length per second.
  // On the ground (the roster's own fixes) they stand still.
  const Json cfg = ParseConfigText("mission: {ego_motion: none}", "test");
  OrbitController c(cfg);
  const double f = FrameFocalPx(CameraFromConfig(cfg), 3840);
  const std::vector<double> east = {-4, 0, 4};  // the zebras, 30 m north of the track
  const double v = 3.0;                         // the drone flies east
  int backoffs = 0;
  double fastest_bl_s = 0;
  std::vector<float> prev_cx(3, 0);
  for (int64_t i = 1; i <= 90; ++i) {
    const double t = (i - 1) / 30.0, e = -3 + v * t;
    std::vector<Detection> dets;
    for (size_t k = 0; k < east.size(); ++k) {
      const Box b = StandingBox(30, east[k] - e, 12, f);
      if (i > 1)
        fastest_bl_s = std::max(fastest_bl_s, std::fabs(b.cx() - prev_cx[k]) * 30.0 / b.w());
      prev_cx[k] = b.cx();
      dets.push_back(Det(b, Pose::kFront));
    }
    FrameInput fr = Frame(i, dets);
    Telemetry tel = StillDrone(fr.t);
    tel.east_m = e;
    tel.ve = v;
    tel.lon_deg = 36.90 + e / (111320.0 * std::cos(0.29 * M_PI / 180));
    fr.telemetry = tel;
    backoffs += c.Step(fr).backoff ? 1 : 0;
  }
  ASSERT_GT(fastest_bl_s, 1.0);  // what the image alone says
  EXPECT_EQ(backoffs, 0);
  for (const RosterEntry& r : c.roster().entries()) EXPECT_LT(r.ground_speed_mps, 1.0);
}

TEST(HerdBackOff, ClimbsRetreatsAndRestsTheAnimalsWhenTracksStartFleeing) {
  // The drone reports standing still: image motion is the animals' own.
  OrbitController c(ParseConfigText("mission: {ego_motion: telemetry}", "test"));
  std::vector<float> x = {900, 1900, 2900};
  float y = 1300;
  auto frame = [&](int64_t i) {
    std::vector<Detection> d;
    for (float xi : x) d.push_back(Det(BoxAt(xi, y, 200, 120), Pose::kFront));
    return TelFrame(i, d);
  };
  int64_t i = 1;
  for (; i <= 20; ++i) {
    const ControlOutput o = c.Step(frame(i));
    ASSERT_FALSE(o.backoff) << "frame " << i;
  }
  ASSERT_EQ(c.roster().entries().size(), 3u);
  // All three run away down the image at 3 body lengths per second.
  int backoffs = 0;
  ControlOutput trip;
  for (int k = 0; k < 30; ++k, ++i) {
    y += 600.f / 30;
    const ControlOutput o = c.Step(frame(i));
    if (o.backoff) {
      ++backoffs;
      trip = o;
    }
  }
  ASSERT_EQ(backoffs, 1);
  EXPECT_EQ(trip.state, MissionState::kHold);
  EXPECT_LT(trip.cmd.vertical, 0);  // climbing (+down)
  EXPECT_LT(trip.cmd.forward, 0);   // retreating
  EXPECT_EQ(c.backoffs(), 1);
  int resting = 0;
  for (const RosterEntry& r : c.roster().entries()) {
    resting += r.state == RosterState::kCoolingDown ? 1 : 0;
  }
  EXPECT_GE(resting, 2);
}

}  // namespace
}  // namespace doac

namespace doac {
namespace {

TEST(HerdPlanner, ATallAnimalIsViewedFromFarther) {
  HerdPlanner p(HerdConfig{});
  RosterEntry zebra, giraffe;
  zebra.height_m = 1.5;
  giraffe.height_m = 5.0;
  for (RosterEntry* r : {&zebra, &giraffe}) r->has_position = r->has_heading = true;
  const double z0 =
      std::hypot(p.Viewpoint(zebra, Pose::kLeft).north_m, p.Viewpoint(zebra, Pose::kLeft).east_m);
  p.SetCamera(7166, 2160);  // 30-degree zoom on a 4K frame
  const HerdPlan z = p.Viewpoint(zebra, Pose::kLeft), g = p.Viewpoint(giraffe, Pose::kLeft);
  EXPECT_NEAR(std::hypot(z.north_m, z.east_m), z0, 1e-9);  // a zebra fits at 20 m
  // 5 m tall at 60 % of 2160 px: 7166 x 5 / 1296 = 27.6 m away (slant).
  const double slant = std::hypot(std::hypot(g.north_m, g.east_m), g.alt_m - 2.5);
  EXPECT_NEAR(slant, 7166 * 5.0 / (0.6 * 2160), 0.05);
}

TEST(HerdPlanner, TheViewpointFollowsTheCamerasPitch) {
  HerdConfig cfg;
  HerdPlanner p(cfg);
  RosterEntry zebra;
  zebra.height_m = 1.5;
  zebra.has_position = zebra.has_heading = true;
  EXPECT_DOUBLE_EQ(p.DepressionDeg(), cfg.view_depression_deg);  // pitch unknown
  p.SetCameraPitch(-30);
  EXPECT_DOUBLE_EQ(p.DepressionDeg(), 30 + cfg.view_below_axis_deg);
  const HerdPlan low = p.Viewpoint(zebra, Pose::kLeft);
  p.SetCameraPitch(-36);
  const HerdPlan high = p.Viewpoint(zebra, Pose::kLeft);
  EXPECT_DOUBLE_EQ(p.DepressionDeg(), 36 + cfg.view_below_axis_deg);
  // The same slant range from higher up: nearer over the ground, farther
  // from the animal in the disturbance metric (height counts 1.5 times).
  EXPECT_GT(high.alt_m, low.alt_m + 1);
  const RosterEntry& z = zebra;
  const SpeciesProfile s;
  EXPECT_GT(p.DisturbanceDistance(z, s, high.north_m, high.east_m, high.alt_m),
            p.DisturbanceDistance(z, s, low.north_m, low.east_m, low.alt_m));
  p.SetCameraPitch(-90);  // a camera looking straight down: at most the steepest usable view
  EXPECT_DOUBLE_EQ(p.DepressionDeg(), cfg.max_view_depression_deg);
  cfg.view_follows_camera = false;
  HerdPlanner fixed(cfg);
  fixed.SetCameraPitch(-40);
  EXPECT_DOUBLE_EQ(fixed.DepressionDeg(), cfg.view_depression_deg);
}

}  // namespace
}  // namespace doac
