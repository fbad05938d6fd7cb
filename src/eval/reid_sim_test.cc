// Re-ID end to end in the simulator: the coat an individual wears in one
// episode is the coat it wears in another (same population seed), so a
// rendered, JPEG-compressed capture of individual i in episode B matches
// individual i of a gallery rendered in episode A, from another viewpoint,
// distance and heading; and the metric counts it so.
#include "eval/reid_sim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "sim/camera.h"
#include "sim/render.h"
#include "sim/scenario.h"

namespace doac {
namespace {
namespace fs = std::filesystem;

sim::World Herd(uint64_t episode_seed) {
  Json cfg = sim::LoadScenario("herd");
  cfg["sim"]["population_seed"] = 3;
  return sim::World(sim::WorldConfigFromConfig(cfg), episode_seed);
}

// Photographs `a` alone from `dist_m`, the line of sight `off_deg` away from
// square on its right (or left) flank, and writes the frame as JPEG.
ReidCapture Shoot(sim::Animal a, bool right, double off_deg, double dist_m, double heading,
                  const std::string& path) {
  a.pos = {0, 0};
  a.heading = heading;
  CameraConfig cc;
  cc.width = 1920, cc.height = 1080, cc.hfov_deg = 30;
  const sim::Camera cam(cc);
  // The bearing from the animal to the camera: its right side is heading + 90.
  const double bearing = heading + (right ? 1 : -1) * (M_PI / 2 + off_deg * M_PI / 180);
  sim::DroneState d;
  d.pos = Eigen::Vector3d(dist_m * std::cos(bearing), dist_m * std::sin(bearing), -4);
  d.yaw = std::atan2(-d.pos.y(), -d.pos.x());
  d.gimbal_pitch_deg = -std::atan2(4 - 0.7 * a.species.height_m, dist_m) * 180 / M_PI;
  const cv::Mat img = sim::RenderView(cam, d, {a}, {});
  cv::imwrite(path, img, {cv::IMWRITE_JPEG_QUALITY, 95});
  double x1 = 1e9, y1 = 1e9, x2 = -1e9, y2 = -1e9;
  for (const Eigen::Vector3d& p : sim::Camera::BodyCorners(a)) {
    Eigen::Vector2d px;
    EXPECT_TRUE(cam.Project(d, p, &px));
    x1 = std::min(x1, px.x()), y1 = std::min(y1, px.y());
    x2 = std::max(x2, px.x()), y2 = std::max(y2, px.y());
  }
  SimCapture c;
  c.animal_id = a.id;
  c.usable = true;
  c.image = path;
  c.rel_azimuth_deg = (right ? 1 : -1) * (90 + off_deg);
  c.true_pose = c.reported_pose = right ? Pose::kRight : Pose::kLeft;
  c.box = c.true_box = Box{static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2),
                           static_cast<float>(y2)};
  SimEpisodeResult r;
  r.captures.push_back(c);
  return QueryCaptures(r).front();
}

TEST(ReidSim, CaptureInEpisodeBMatchesTheSameIndividualInEpisodeA) {
  const fs::path dir = fs::path(::testing::TempDir()) / "reid_sim_e2e";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const sim::World a = Herd(1), b = Herd(2);
  constexpr int kIndividuals = 4;
  std::vector<ReidCapture> gallery, queries;
  for (int i = 0; i < kIndividuals; ++i) {
    for (bool right : {true, false}) {
      gallery.push_back(Shoot(a.animals()[i], right, 0, 9.0, 0.3 * i,
                              (dir / ("a" + std::to_string(i) + (right ? "r" : "l") + ".jpg"))));
    }
    // Episode B: elsewhere, another heading, 10 degrees off square, farther.
    queries.push_back(Shoot(b.animals()[i], true, 10, 10.5, 2.0 - 0.4 * i,
                            (dir / ("b" + std::to_string(i) + "r.jpg"))));
  }
  const ReidGallery g(gallery, IdentifyConfig{});
  const ReidMetrics m = g.Evaluate(queries);
  ASSERT_EQ(m.rows.size(), static_cast<size_t>(kIndividuals));
  for (int i = 0; i < kIndividuals; ++i) {
    const ReidQuery& q = m.rows[i];
    EXPECT_TRUE(q.in_gallery) << i;
    EXPECT_EQ(q.rank1, "animal-" + std::to_string(i)) << i;
    EXPECT_TRUE(q.verified) << i << ": " << q.inliers << " inliers";
  }
  EXPECT_EQ(m.individuals_identified, kIndividuals);
  EXPECT_EQ(m.wrong_verified, 0);
  EXPECT_DOUBLE_EQ(m.Rank1(), 1.0);
  const SimReid s = SummarizeReid({m});
  EXPECT_DOUBLE_EQ(s.usable_rank1, 1.0);
  EXPECT_DOUBLE_EQ(s.identified_per_flight, kIndividuals);

  // Another population: the same places and views, other zebras. Nothing
  // verifies (the matcher's threshold holds).
  Json cfg = sim::LoadScenario("herd");
  cfg["sim"]["population_seed"] = 4;
  const sim::World other(sim::WorldConfigFromConfig(cfg), 2);
  std::vector<ReidCapture> strangers;
  for (int i = 0; i < kIndividuals; ++i) {
    strangers.push_back(Shoot(other.animals()[i], true, 10, 10.5, 2.0 - 0.4 * i,
                              (dir / ("s" + std::to_string(i) + "r.jpg"))));
  }
  const ReidMetrics none = g.Evaluate(strangers);
  EXPECT_EQ(none.identified, 0);
  EXPECT_EQ(none.wrong_verified, 0);
  fs::remove_all(dir);
}

TEST(ReidSim, SweepPhotographsTheGalleryIndividualsAtTheAskedSizes) {
  const fs::path dir = fs::path(::testing::TempDir()) / "reid_sim_sweep";
  fs::remove_all(dir);
  Json cfg = SimMissionConfig(Json::object(), sim::LoadScenario("herd"), {});
  ReidCapture g;
  g.animal_id = 2;
  g.photo.flank = FlankGroup::kLeft;
  ReidSweep sw;
  sw.off_deg = {0};
  sw.box_px = {600};
  const std::vector<ReidCapture> v = SweepCaptures(cfg, 5, {g, g}, sw, dir.string());
  ASSERT_EQ(v.size(), 1u);  // one view per individual and flank, however many photos
  EXPECT_EQ(v[0].animal_id, 2);
  EXPECT_EQ(v[0].photo.flank, FlankGroup::kLeft);
  EXPECT_GE(v[0].box_px, 590);
  EXPECT_LE(v[0].box_px, 710);
  EXPECT_LT(v[0].flank_off_deg, 7.5);
  EXPECT_TRUE(v[0].usable);
  EXPECT_TRUE(fs::is_regular_file(v[0].photo.image_path));
  fs::remove_all(dir);
}

TEST(ReidSim, ColumnsAndJsonOnlyWhenMeasured) {
  SimAggregate plain;
  plain.policy = "orbit";
  EXPECT_EQ(CompareTable({plain}).find("reid_"), std::string::npos);
  EXPECT_FALSE(AggregateJson(plain).contains("reid"));
  SimAggregate r = plain;
  ReidMetrics m;
  m.queries = m.in_gallery = m.correct = m.identified = 2;
  m.individuals_identified = 1;
  r.reid = SummarizeReid({m, ReidMetrics{}});
  EXPECT_NE(CompareTable({plain, r}).find("reid_ids/flight"), std::string::npos);
  EXPECT_NE(CompareMarkdown({r}).find("| 1.000/- |"), std::string::npos) << CompareMarkdown({r});
  const Json j = AggregateJson(r);
  EXPECT_EQ(j["reid"]["flights"], 2);
  EXPECT_DOUBLE_EQ(j["reid"]["identified_individuals_per_flight"].get<double>(), 0.5);
  EXPECT_TRUE(j["reid"]["usable_rank1_accuracy"].is_null());
}

TEST(ReidSim, BinsTableNamesTheBins) {
  ReidQuery q;
  q.in_gallery = true;
  q.correct = q.verified = true;
  q.capture.flank_off_deg = 10;
  q.capture.box_px = 550;
  const std::string md = ReidBinsMarkdown({q});
  EXPECT_NE(md.find("| 7.5-15.0 | 1.00 (1) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 500-600 | 1.00 (1) |"), std::string::npos) << md;
}

}  // namespace
}  // namespace doac
