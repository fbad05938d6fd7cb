// What a detector outputs is checked where it enters doac: a non-finite or
// inverted box never reaches a mission (core/sanitize.h).
#include <gtest/gtest.h>
#include <torch/script.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "perception/fixture_models.h"
#include "perception/model_files.h"
#include "perception/perceiver.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

TEST(PerceiverSanitize, NonFiniteDetectorOutputIsDroppedAndReportedOnce) {
  const fs::path dir =
      fs::path(testing::TempDir()) / ("perceiver_sanitize_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const float nan = std::nanf("");
  WriteFixedDetector((dir / "det.pt").string(),
                     {{320, 320, 100, 50, 0, 0.9f},     // a real box
                      {100, 100, nan, 40, 0, 0.95f},    // NaN width
                      {500, 500, -80, -60, 0, 0.92f}},  // inverted (negative size)
                     {"zebra"}, 640);
  PerceptionOptions o;
  o.detector_path = (dir / "det.pt").string();
  o.warmup = 0;
  testing::internal::CaptureStderr();
  {
    auto p = MakePerceiver(o);
    const cv::Mat frame(640, 640, CV_8UC3, cv::Scalar(40, 90, 40));
    for (int i = 0; i < 3; ++i) {
      const std::vector<Detection> dets = p->Process(frame);
      ASSERT_EQ(dets.size(), 1u);
      EXPECT_NEAR(dets[0].box.w(), 100, 1);
      EXPECT_TRUE(std::isfinite(dets[0].box.x1));
    }
  }
  const std::string err = testing::internal::GetCapturedStderr();
  const std::string origin = "detector " + (dir / "det.pt").string() + ": dropped ";
  EXPECT_NE(err.find(origin), std::string::npos) << err;
  EXPECT_EQ(err.find(origin), err.rfind(origin)) << err;  // once
  EXPECT_NE(err.find("dropped 6 detections (3 inverted or empty box, 3 non-finite box)"),
            std::string::npos)
      << err;
}

// Abuse (issue 26): a pose model answering NaN gave a uniform pose nobody
// saw; now it is "no pose", dropped and reported like any sanitizer fault.
TEST(PerceiverSanitize, NanPoseLogitsAreNoPoseAndReportedOnce) {
  const fs::path dir =
      fs::path(testing::TempDir()) / ("perceiver_nan_pose_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  WriteFixedDetector((dir / "det.pt").string(), {{320, 320, 100, 50, 0, 0.9f}}, {"zebra"}, 640);
  const float nan = std::nanf("");
  WriteFixedPoseClassifier(
      (dir / "pose.pt").string(), {0, 0, 0, nan, 0, 0, 0, 0},
      {"front", "front-left", "front-right", "left", "right", "back-left", "back-right", "back"},
      {}, 56);
  PerceptionOptions o;
  o.detector_path = (dir / "det.pt").string();
  o.pose_path = (dir / "pose.pt").string();
  o.warmup = 0;
  testing::internal::CaptureStderr();
  {
    auto p = MakePerceiver(o);
    const cv::Mat frame(640, 640, CV_8UC3, cv::Scalar(40, 90, 40));
    for (int i = 0; i < 2; ++i) {
      const std::vector<Detection> dets = p->Process(frame);
      ASSERT_EQ(dets.size(), 1u);              // the detection stays
      EXPECT_FALSE(dets[0].pose.has_value());  // without a pose
    }
  }
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("dropped 2 pose vectors (2 not probabilities)"), std::string::npos) << err;
}

TEST(PerceiverSanitize, ModelAllocationFailureIsOneLine) {
  const fs::path dir =
      fs::path(testing::TempDir()) / ("perceiver_alloc_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A detector whose config.txt asks for a 1x3x1048576x1048576 input (13 TB).
  torch::jit::Module m("Huge");
  m.define(R"JIT(
    def forward(self, x):
        return x
  )JIT");
  const std::string path = (dir / "huge.pt").string();
  SaveModule(m, path, {{"config.txt", YoloConfigJson({"zebra"}, 1048576)}});
  PerceptionOptions o;
  o.detector_path = path;
  o.warmup = 0;
  o.freeze = false;
  try {
    MakePerceiver(o);
    FAIL();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind(path + ": cannot set up the models: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("allocate"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace doac
