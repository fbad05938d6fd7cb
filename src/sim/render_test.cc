// The renderer never aborts: whatever the geometry (an animal's head at the
// lens, bodies behind the camera, the drone inside a bush), RenderView and
// RenderTrajectory draw a picture. OpenCV aborts on a line thicker than
// 32767 px, which a head 10 cm from a 4K zoom lens used to ask for.
#include "sim/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/scenario.h"

namespace doac::sim {
namespace {

// The focal length of the simulator's 4K zoom camera (1280 px at 30
// degrees: 7166 px), where sizes explode, on a small frame that draws fast.
CameraConfig Zoom() {
  CameraConfig c;
  c.width = 1280;
  c.height = 720;
  c.hfov_deg = 10;
  return c;
}

TEST(Render, HeadAtTheLensDrawsInsteadOfAborting) {
  World w(WorldConfigFromConfig(LoadScenario("single")), 1);
  Animal& a = w.mutable_animals()[0];
  a.pos = {10, 0};
  a.heading = M_PI;  // head toward the drone
  const Camera cam(Zoom());
  // The head is 0.6 L in front of the body centre at 0.95 H: put the lens a
  // hand's width in front of it, then at it, then just behind it.
  const double head_n = 10 - 0.6 * a.species.length_m, head_z = -0.95 * a.species.height_m;
  // Looking down steeply, the top of the head can fall behind the lens
  // while the head itself is in front of it.
  for (double pitch : {0.0, -30.0, -60.0, -85.0}) {
    const double p = pitch * M_PI / 180;
    const Eigen::Vector3d fwd(std::cos(p), 0, -std::sin(p));  // NED, down positive
    for (double gap : {0.5, 0.2, 0.15, 0.11, 0.1, 0.05, 0.0, -0.05, -1.0}) {
      DroneState d = w.drone();
      d.pos = Eigen::Vector3d(head_n, 0, head_z) - gap * fwd;
      d.yaw = 0;
      d.gimbal_pitch_deg = pitch;
      const cv::Mat img = RenderView(cam, d, w.animals(), w.bushes());
      EXPECT_EQ(img.cols, 1280) << pitch << " " << gap;
      EXPECT_EQ(img.rows, 720) << pitch << " " << gap;
    }
  }
}

TEST(Render, EveryScenarioManySeedsAnyViewpoint) {
  const Camera cam(Zoom());
  int drawn = 0;
  for (const std::string& name : BuiltinScenarioNames()) {
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      World w(WorldConfigFromConfig(LoadScenario(name)), seed);
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> u(-1, 1);
      for (int k = 0; k < 4; ++k) {
        // Near an animal (inside it, at its head, a few metres off), any
        // yaw, any gimbal pitch, any altitude down to the grass.
        const Animal& a = w.animals()[rng() % w.animals().size()];
        DroneState d = w.drone();
        const double r = k == 0 ? 0.05 : 4 * (u(rng) + 1);
        d.pos = Eigen::Vector3d(a.pos.x() + r * u(rng), a.pos.y() + r * u(rng),
                                -(0.2 + 2.5 * (u(rng) + 1)));
        d.yaw = M_PI * u(rng);
        d.gimbal_pitch_deg = -45 * (u(rng) + 1);
        const cv::Mat img = RenderView(cam, d, w.animals(), w.bushes());
        ASSERT_EQ(img.cols, 1280) << name << " seed " << seed;
        ++drawn;
        w.Step(0.5, Command{});
      }
      TrajectoryPicture pic;
      pic.path.push_back({0, w.drone().pos, 0});
      pic.path.push_back({1, Eigen::Vector3d(1e7, -1e7, -20), 1});  // absurdly far
      pic.bushes = w.bushes();
      pic.animals_final = w.animals();
      pic.captures.push_back({Eigen::Vector2d(0, 0), Eigen::Vector2d(1e9, 1e9), true});
      EXPECT_EQ(RenderTrajectory(pic).cols, 1000);
    }
  }
  EXPECT_EQ(drawn, 5 * 5 * 4);
}

// The appearance check renders only the box it asks about: inside the clip
// the picture is the whole frame's, pixel for pixel (coat, lighting, blur).
TEST(Render, AClippedRenderEqualsTheWholeFrameInsideTheClip) {
  World w(WorldConfigFromConfig(LoadScenario("herd")), 3);
  CameraConfig cc;
  cc.width = 1280;
  cc.height = 720;
  cc.hfov_deg = 30;
  const Camera cam(cc);
  int compared = 0;
  const std::vector<Animal> animals = w.animals();
  for (const Animal& a : animals) {
    DroneState& d = w.mutable_drone();
    d.pos = Eigen::Vector3d(a.pos.x() - 20, a.pos.y(), -10);
    d.yaw = 0;
    d.gimbal_pitch_deg = -25;
    const cv::Mat full = RenderView(cam, d, w.animals(), w.bushes());
    for (const AnimalView& v : cam.Observe(w)) {
      if (!v.in_frame || v.box.w() < 40) continue;
      const cv::Rect clip(cv::Point(static_cast<int>(v.box.x1), static_cast<int>(v.box.y1)),
                          cv::Point(static_cast<int>(v.box.x2), static_cast<int>(v.box.y2)));
      const cv::Mat part = RenderView(cam, d, w.animals(), w.bushes(), clip);
      const cv::Rect in = clip & cv::Rect(0, 0, full.cols, full.rows);
      EXPECT_EQ(cv::norm(full(in), part(in), cv::NORM_INF), 0) << "animal " << v.animal_id;
      ++compared;
    }
    if (compared >= 3) break;
  }
  EXPECT_GE(compared, 3);
}

}  // namespace
}  // namespace doac::sim
