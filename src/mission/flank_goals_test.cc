#include "mission/flank_goals.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "mission/ground_position.h"
#include "mission/orbit_config.h"

namespace doac {
namespace {

SpeciesProfile Zebra() { return SpeciesTable::FromConfig(Json::object()).Get("zebra", "t"); }

TEST(FlankGoals, BothFlanksThenComplete) {
  FlankBurstConfig c;
  c.frames_per_flank = 2;
  c.frame_interval_s = 0.5;
  c.burst_s = 10;
  FlankGoals g(c);
  const SpeciesProfile z = Zebra();
  EXPECT_EQ(g.Goals(1, z), (std::vector<Pose>{Pose::kLeft, Pose::kRight}));
  EXPECT_TRUE(g.Ready(1, 0));
  g.Captured(1, Pose::kRight, 1.0);
  EXPECT_TRUE(g.InBurst(1));
  EXPECT_EQ(g.Goals(1, z), std::vector<Pose>{Pose::kRight});  // the burst's flank only
  EXPECT_FALSE(g.Ready(1, 1.2));
  EXPECT_TRUE(g.Ready(1, 1.5));
  g.Captured(1, Pose::kRight, 1.5);  // second frame: the flank is collected
  EXPECT_FALSE(g.InBurst(1));
  EXPECT_EQ(g.Goals(1, z), std::vector<Pose>{Pose::kLeft});
  EXPECT_FALSE(g.Complete(1, z));
  g.Captured(1, Pose::kLeft, 5);
  EXPECT_FALSE(g.Complete(1, z));
  EXPECT_FALSE(g.Update(1, 14.9));
  EXPECT_TRUE(g.Update(1, 15));  // burst time is up with one frame
  EXPECT_TRUE(g.Complete(1, z));
  EXPECT_TRUE(g.Goals(1, z).empty());
  EXPECT_EQ(g.Collected(1), (std::vector<Pose>{Pose::kRight, Pose::kLeft}));
  // Another individual is untouched.
  EXPECT_FALSE(g.Complete(2, z));
}

TEST(FlankGoals, SpeciesWithoutFlanksWantsOnePictureOfAnySurface) {
  const SpeciesProfile e = SpeciesTable::FromConfig(Json::object()).Get("elephant", "t");
  ASSERT_TRUE(e.flanks.empty());
  FlankBurstConfig c;
  c.frames_per_flank = 1;
  FlankGoals g(c);
  EXPECT_EQ(g.Goals(3, e), e.surfaces);
  g.Captured(3, Pose::kFront, 0);
  EXPECT_TRUE(g.Complete(3, e));
}

TEST(FlankGoals, FinishClosesABurst) {
  FlankGoals g;
  const SpeciesProfile z = Zebra();
  g.Captured(1, Pose::kLeft, 0);
  g.Finish(1);
  EXPECT_EQ(g.Collected(1), std::vector<Pose>{Pose::kLeft});
}

TEST(FlankGoals, SpeciesFlanksFromConfig) {
  const SpeciesTable t = SpeciesTable::FromConfig(
      ParseConfigText("species: {zebra: {flanks: [right]}, rhino: {body_length_m: 3.8}}", "t"));
  EXPECT_EQ(t.Get("zebra", "t").flanks, std::vector<Pose>{Pose::kRight});
  EXPECT_EQ(t.Get("rhino", "t").flanks, (std::vector<Pose>{Pose::kLeft, Pose::kRight}));
  EXPECT_EQ(t.Get("giraffe", "t").flanks, (std::vector<Pose>{Pose::kLeft, Pose::kRight}));
  EXPECT_THROW(SpeciesTable::FromConfig(ParseConfigText("species: {zebra: {flanks: [up]}}", "t")),
               Error);
  EXPECT_THROW(
      SpeciesTable::FromConfig(ParseConfigText("species: {zebra: {flanks: [left, left]}}", "t")),
      Error);
  // A flank must be one of the surfaces.
  EXPECT_THROW(SpeciesTable::FromConfig(ParseConfigText(
                   "species: {zebra: {surfaces: [left], flanks: [left, right]}}", "t")),
               Error);
  EXPECT_THROW(
      FlankBurstConfigFromConfig(ParseConfigText("mission: {orbit: {flank_frames: 0}}", "t")),
      Error);
  const SpeciesProfile narrowed = Zebra().WithGoals({Pose::kRight});
  EXPECT_TRUE(narrowed.Wants(Pose::kRight));
  EXPECT_FALSE(narrowed.Wants(Pose::kLeft));
}

// config/default.yaml says what the code does without it (the new keys).
TEST(FlankGoals, DefaultYamlMatchesBuiltInDefaults) {
  const Json y = LoadConfigFile(std::string(DOAC_SOURCE_DIR) + "/config/default.yaml");
  const Json e = Json::object();
  const FlankBurstConfig a = FlankBurstConfigFromConfig(y), b = FlankBurstConfigFromConfig(e);
  EXPECT_EQ(a.frames_per_flank, b.frames_per_flank);
  EXPECT_EQ(a.frame_interval_s, b.frame_interval_s);
  EXPECT_EQ(a.burst_s, b.burst_s);
  const OrbitConfig o = OrbitConfigFromConfig(y), p = OrbitConfigFromConfig(e);
  EXPECT_EQ(o.edge_margin_frac, p.edge_margin_frac);
  EXPECT_EQ(o.frame_fill_max, p.frame_fill_max);
  EXPECT_EQ(o.orbit_fill, p.orbit_fill);
  const PositionErrors q = PositionErrorsFromConfig(y), r = PositionErrorsFromConfig(e);
  EXPECT_EQ(q.gps_sigma_m, r.gps_sigma_m);
  EXPECT_EQ(q.altitude_sigma_m, r.altitude_sigma_m);
  EXPECT_EQ(q.pitch_sigma_deg, r.pitch_sigma_deg);
  EXPECT_EQ(q.heading_sigma_deg, r.heading_sigma_deg);
  EXPECT_EQ(q.box_bottom_sigma_frac, r.box_bottom_sigma_frac);
  EXPECT_EQ(q.min_depression_deg, r.min_depression_deg);
  const SpeciesTable ty = SpeciesTable::FromConfig(y), te = SpeciesTable::FromConfig(e);
  for (const std::string& n : te.Names()) {
    EXPECT_EQ(ty.Get(n, "t").flanks, te.Get(n, "t").flanks) << n;
  }
}

}  // namespace
}  // namespace doac
