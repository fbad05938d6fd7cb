// Helpers shared by the src/train tests (built only into doac_train_test),
// and the tests that the helpers do what the other tests rely on.
#include "train/train_test_util.h"

#include <gtest/gtest.h>
#include <torch/script.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace doac::testing {
namespace fs = std::filesystem;

cv::Mat RenderPoseShape(Pose pose, uint64_t seed, int size) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  cv::Mat img(size, size, CV_8UC3,
              cv::Scalar(60 + 60 * u(rng), 110 + 60 * u(rng), 60 + 50 * u(rng)));
  cv::Mat noise(size, size, CV_8UC3);
  cv::RNG cv_rng(seed);  // not cv::theRNG(): the same seed must give the same image
  cv_rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(12));
  img += noise;
  // Head direction: pose i at 90 + 45 i degrees (math convention, y up):
  // front up, left -x, back down, right +x. Mirroring x maps i to 8 - i.
  const double a = (90.0 + 45.0 * static_cast<int>(pose)) * M_PI / 180.0;
  const double dx = std::cos(a), dy = -std::sin(a);  // image y points down
  const double s = size * (0.85 + 0.2 * u(rng));
  const cv::Point2d c(size / 2.0 + (u(rng) - 0.5) * 0.12 * size,
                      size / 2.0 + (u(rng) - 0.5) * 0.12 * size);
  const double len = 0.30 * s, wid = 0.12 * s;
  const cv::Scalar body(40 + 80 * u(rng), 70 + 80 * u(rng), 110 + 80 * u(rng));
  cv::ellipse(img, cv::RotatedRect(c, cv::Size2f(2 * len, 2 * wid), -a * 180.0 / M_PI), body,
              cv::FILLED, cv::LINE_AA);
  const cv::Point2d head(c.x + dx * len * 0.95, c.y + dy * len * 0.95);
  cv::circle(img, head, static_cast<int>(0.09 * s), cv::Scalar(30, 30, 220), cv::FILLED,
             cv::LINE_AA);
  return img;
}

std::string WriteSyntheticDataset(const std::string& dir, int n_per_class, uint64_t seed,
                                  const std::string& extra_class) {
  for (Pose p : AllPoses()) {
    const fs::path cd = fs::path(dir) / PoseName(p);
    fs::create_directories(cd);
    for (int i = 0; i < n_per_class; ++i) {
      const uint64_t s = seed * 1000003 + static_cast<int>(p) * 1009 + i;
      cv::imwrite((cd / (std::to_string(i) + ".png")).string(), RenderPoseShape(p, s));
    }
  }
  if (!extra_class.empty()) {
    const fs::path cd = fs::path(dir) / extra_class;
    fs::create_directories(cd);
    for (int i = 0; i < n_per_class; ++i) {
      cv::Mat img(96, 96, CV_8UC3);
      cv::RNG cv_rng(seed * 7919 + i);
      cv_rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(40), cv::Scalar::all(200));
      cv::imwrite((cd / (std::to_string(i) + ".png")).string(), img);
    }
  }
  return dir;
}

void WriteTinyBackbone(const std::string& path, int grid) {
  torch::jit::Module m("TinyBackbone");
  m.define("def forward(self, x):\n    return torch.adaptive_avg_pool2d(x, [" +
           std::to_string(grid) + ", " + std::to_string(grid) + "]).flatten(1)\n");
  m.save(path);
}

std::string FreshDir(const std::string& name) {
  // One folder per process: CTest runs each test as its own process, in
  // parallel, and two tests must never share files.
  const fs::path d =
      fs::path(DOAC_BINARY_DIR) / "train_test_tmp" / (std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

}  // namespace doac::testing

namespace doac::testing {
namespace {

double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::mean(d)[0];
}

// The augmentation and training tests lean on these: the same seed draws the
// same image, and a horizontal flip shows exactly the mirrored pose.
TEST(TrainTestUtil, PoseShapeIsDeterministicAndMirrorsLikeThePose) {
  const cv::Mat a = RenderPoseShape(Pose::kFrontLeft, 5), b = RenderPoseShape(Pose::kFrontLeft, 5);
  ASSERT_EQ(a.size(), cv::Size(96, 96));
  EXPECT_EQ(MeanAbsDiff(a, b), 0.0);
  EXPECT_GT(MeanAbsDiff(a, RenderPoseShape(Pose::kFrontLeft, 6)), 1.0);
  // The red head disc: left of centre for left, right of centre for right.
  auto head_x = [](const cv::Mat& m) {
    cv::Mat red;
    cv::inRange(m, cv::Scalar(0, 0, 180), cv::Scalar(90, 90, 255), red);
    return cv::moments(red, true).m10 / std::max(1.0, cv::moments(red, true).m00);
  };
  EXPECT_LT(head_x(RenderPoseShape(Pose::kLeft, 1)), 48);
  EXPECT_GT(head_x(RenderPoseShape(Pose::kRight, 1)), 48);
  cv::Mat flipped;
  cv::flip(RenderPoseShape(Pose::kLeft, 1), flipped, 1);
  EXPECT_GT(head_x(flipped), 48);
}

TEST(TrainTestUtil, SyntheticDatasetAndFreshDirs) {
  const std::string dir = FreshDir("util_dataset");
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_NE(FreshDir("util_other"), dir);
  WriteSyntheticDataset(dir, 2, 1, "clutter");
  int folders = 0, images = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++folders;
    for (const auto& f : fs::directory_iterator(e.path())) images += f.path().extension() == ".png";
  }
  EXPECT_EQ(folders, 9);  // 8 poses + clutter
  EXPECT_EQ(images, 18);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "front-left" / "0.png"));
  fs::remove_all(dir);
}

TEST(TrainTestUtil, TinyBackboneFeaturesHaveTheDocumentedSize) {
  const std::string dir = FreshDir("util_backbone");
  WriteTinyBackbone(dir + "/b.pt", 4);
  torch::jit::Module m = torch::jit::load(dir + "/b.pt");
  const torch::Tensor y = m.forward({torch::rand({2, 3, 32, 32})}).toTensor();
  EXPECT_EQ(y.size(0), 2);
  EXPECT_EQ(y.size(1), 3 * 4 * 4);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace doac::testing
