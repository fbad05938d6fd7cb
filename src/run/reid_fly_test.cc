// A live flight's captures carry the re-identification fields and export:
// a video played in real time, a TorchScript detector and pose classifier,
// the simulated vehicle.
#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/atomic_file.h"
#include "export/export.h"
#include "perception/fixture_models.h"
#include "run/fly.h"

namespace doac {
namespace {

TEST(ReidFly, LiveCapturesCarryTheFieldsAndExport) {
  const std::string dir = ::testing::TempDir() + "/doac_reid_fly_" + std::to_string(::getpid());
  MakeDirs(dir);
  // A red "animal" on green ground, growing, in the middle of the frame.
  const std::string video = dir + "/blob.avi";
  cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(640, 360));
  ASSERT_TRUE(w.isOpened());
  for (int i = 0; i < 75; ++i) {
    cv::Mat f(360, 640, CV_8UC3, cv::Scalar(40, 140, 60));
    const int s = 80 + i;
    cv::rectangle(f, cv::Rect(320 - s / 2, 180 - s / 3, s, 2 * s / 3), cv::Scalar(20, 20, 230),
                  cv::FILLED);
    w.write(f);
  }
  w.release();
  FlyOptions o;
  o.vehicle_url = "sim";
  o.video = video;
  o.perception.detector_path = dir + "/blob_detector.torchscript";
  WriteRedBlobDetector(o.perception.detector_path, {"zebra"}, 320);
  // The classifier always says "left".
  o.perception.pose_path = dir + "/left.torchscript";
  std::vector<std::string> names;
  std::vector<float> logits;
  for (Pose p : AllPoses()) {
    names.push_back(PoseName(p));
    logits.push_back(p == Pose::kLeft ? 6.f : 0.f);
  }
  WriteFixedPoseClassifier(o.perception.pose_path, logits, names);
  o.perception.threads = 1;
  o.profile = "orbit";
  o.config = ParseConfigText(
      "mission: {capture: {min_box_w_px: 60, min_box_h_px: 40, size_margin: 0},"
      " orbit: {flank_frames: 2, flank_frame_interval_s: 0.2}, guard: {enabled: false}}",
      "test");
  o.out_dir = dir + "/run";
  const FlySummary s = RunFly(o);
  ASSERT_GT(s.captures, 0);
  const std::vector<ExportCapture> caps = ReadCaptures({o.out_dir});
  ASSERT_FALSE(caps.empty());
  for (const ExportCapture& c : caps) {
    EXPECT_EQ(c.rec.mission_id.rfind("fly:", 0), 0u) << c.rec.mission_id;
    EXPECT_EQ(c.rec.detector, "blob_detector.torchscript");
    ASSERT_TRUE(c.rec.flank.has_value());
    EXPECT_EQ(*c.rec.flank, Pose::kLeft);
    ASSERT_TRUE(c.rec.quality.has_value());
    EXPECT_GT(c.rec.quality->laplacian_var, 0);
    EXPECT_FALSE(c.rec.time_utc.empty());  // the wall clock of the flight
    EXPECT_FALSE(c.image_path.empty());
  }
  const ExportSummary e =
      Export({o.out_dir}, ExportFormat::kLca, ExportConfigFromConfig(Json::object()), dir + "/lca");
  EXPECT_EQ(e.captures_exported, static_cast<int>(caps.size()));
}

}  // namespace
}  // namespace doac
