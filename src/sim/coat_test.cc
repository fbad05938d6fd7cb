// Individual coats: who an animal is depends on the population seed and its
// index, never on the episode seed; individuals differ, and so do the two
// flanks of one zebra. DOAC_COAT_DUMP=DIR writes the textures and a
// rendered side view there as PNG, for looking at.
#include "sim/coat.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "sim/camera.h"
#include "sim/render.h"
#include "sim/scenario.h"

namespace doac::sim {
namespace {

// Mean absolute difference of two images, 0..255.
double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

// Share of dark texels (the stripes).
double DarkShare(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(g < 128) / static_cast<double>(g.total());
}

void Dump(const std::string& name, const cv::Mat& img) {
  const char* dir = std::getenv("DOAC_COAT_DUMP");
  if (dir && *dir) cv::imwrite(std::string(dir) + "/" + name + ".png", img);
}

World HerdWorld(uint64_t episode_seed, int population_seed, const std::string& scenario = "herd") {
  Json cfg = LoadScenario(scenario);
  cfg["sim"]["population_seed"] = population_seed;
  return World(WorldConfigFromConfig(cfg), episode_seed);
}

std::shared_ptr<const Coat> CoatOf(const Animal& a) {
  const double L = a.species.length_m, W = a.species.width_m, H = a.species.height_m;
  const double ry = 0.5 * W, rz = 0.27 * H;
  const double girth = M_PI * (3 * (ry + rz) - std::sqrt((3 * ry + rz) * (ry + 3 * rz)));
  return CachedCoat(a.species.name, a.coat, 0.8 * L, girth);
}

TEST(Coat, SamePopulationSameIndividualsInEveryEpisode) {
  const World a = HerdWorld(1, 7), b = HerdWorld(2, 7), other = HerdWorld(1, 8);
  ASSERT_EQ(a.animals().size(), b.animals().size());
  for (size_t i = 0; i < a.animals().size(); ++i) {
    EXPECT_EQ(a.animals()[i].coat, b.animals()[i].coat) << i;
    EXPECT_NE(a.animals()[i].coat, other.animals()[i].coat) << i;
    // The episodes differ in where the animals are, not in who they are.
    EXPECT_NE(a.animals()[i].pos, b.animals()[i].pos) << i;
  }
  // The texture itself is made afresh, bit for bit the same.
  const Animal& z = a.animals()[3];
  const Coat c1 = MakeCoat("zebra", z.coat, 2.0, 1.5), c2 = MakeCoat("zebra", z.coat, 2.0, 1.5);
  EXPECT_EQ(MeanAbsDiff(c1.texture(), c2.texture()), 0.0);
  EXPECT_EQ(c1.kind, CoatKind::kStripes);
}

TEST(Coat, PopulationSeedLeavesTheWorldAlone) {
  // Appearance only: positions, headings and the world's history are the
  // episode seed's alone.
  World a = HerdWorld(5, 1), b = HerdWorld(5, 99);
  for (int k = 0; k < 300; ++k) {
    a.Step(0.1, Command{});
    b.Step(0.1, Command{});
  }
  for (size_t i = 0; i < a.animals().size(); ++i) {
    EXPECT_EQ(a.animals()[i].pos, b.animals()[i].pos) << i;
    EXPECT_EQ(a.animals()[i].heading, b.animals()[i].heading) << i;
  }
  EXPECT_EQ(a.drone().pos, b.drone().pos);
}

TEST(Coat, IndividualsDiffer) {
  const World w = HerdWorld(1, 1);
  std::vector<std::shared_ptr<const Coat>> coats;
  for (int i = 0; i < 6; ++i) coats.push_back(CoatOf(w.animals()[i]));
  for (size_t i = 0; i < coats.size(); ++i) {
    const double dark = DarkShare(coats[i]->texture());
    EXPECT_GT(dark, 0.25) << i;  // stripes, of varying width, cover a fair share
    EXPECT_LT(dark, 0.75) << i;
    Dump("zebra" + std::to_string(i), coats[i]->texture());
    for (size_t j = 0; j < i; ++j) {
      for (bool right : {true, false}) {
        // Two random stripe patterns disagree on about half of the texels.
        EXPECT_GT(MeanAbsDiff(FlankOf(*coats[i], right), FlankOf(*coats[j], right)), 60)
            << i << " vs " << j;
      }
    }
  }
}

TEST(Coat, TheTwoFlanksOfAZebraDiffer) {
  const World w = HerdWorld(1, 1);
  for (int i = 0; i < 4; ++i) {
    const std::shared_ptr<const Coat> c = CoatOf(w.animals()[i]);
    const cv::Mat r = FlankOf(*c, true), l = FlankOf(*c, false);
    EXPECT_GT(MeanAbsDiff(r, l), 60) << i;
    cv::Mat lf;  // nor is one the other's mirror image
    cv::flip(l, lf, 1);
    EXPECT_GT(MeanAbsDiff(r, lf), 60) << i;
  }
}

TEST(Coat, GiraffePatchesAndPlainCoats) {
  const World g = HerdWorld(1, 1, "giraffe");
  const std::shared_ptr<const Coat> g0 = CoatOf(g.animals()[0]), g1 = CoatOf(g.animals()[1]);
  EXPECT_EQ(g0->kind, CoatKind::kPatches);
  Dump("giraffe0", g0->texture());
  EXPECT_GT(MeanAbsDiff(FlankOf(*g0, true), FlankOf(*g1, true)), 20);
  EXPECT_GT(MeanAbsDiff(FlankOf(*g0, true), FlankOf(*g0, false)), 20);
  // Nothing to tell onagers apart by: one colour over each flank.
  const Coat o = MakeCoat("onager", CoatKey(1, 0), 1.8, 1.2);
  EXPECT_EQ(o.kind, CoatKind::kPlain);
  cv::Scalar mean, sd;
  cv::meanStdDev(FlankOf(o, true), mean, sd);
  EXPECT_LT(sd[0] + sd[1] + sd[2], 3);
}

TEST(Coat, RenderedOnTheFlankInPerspective) {
  // A zebra heading east, the camera 15 m south of it looking north: its
  // right flank fills a patch of the frame, striped.
  World w = HerdWorld(1, 1, "single");
  Animal& a = w.mutable_animals()[0];
  a.pos = {0, 0};
  a.heading = M_PI / 2;
  CameraConfig cc;
  cc.width = 1920, cc.height = 1080, cc.hfov_deg = 30;
  const Camera cam(cc);
  DroneState d = w.drone();
  d.pos = Eigen::Vector3d(-15, 0, -3);
  d.yaw = 0;
  d.vel.setZero(), d.gust.setZero();
  d.gimbal_pitch_deg = -5;
  const cv::Mat img = RenderView(cam, d, w.animals(), w.bushes());
  Dump("side_view", img);
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.Project(d, Eigen::Vector3d(0, 0, -0.7 * a.species.height_m), &px));
  const cv::Rect mid(static_cast<int>(px.x()) - 60, static_cast<int>(px.y()) - 20, 120, 40);
  const double dark = DarkShare(img(mid));
  EXPECT_GT(dark, 0.15);
  EXPECT_LT(dark, 0.85);
  // Another population: another zebra at the same place.
  const World other = HerdWorld(1, 2, "single");
  std::vector<Animal> animals = w.animals();
  animals[0].coat = other.animals()[0].coat;
  const cv::Mat img2 = RenderView(cam, d, animals, w.bushes());
  EXPECT_GT(MeanAbsDiff(img(mid), img2(mid)), 30);
}

}  // namespace
}  // namespace doac::sim
