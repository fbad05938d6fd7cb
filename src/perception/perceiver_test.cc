// End to end through the real loaders: TorchScript files written by
// fixture_models.h (and a few built here) are loaded by MakePerceiver.
#include "perception/perceiver.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "perception/fixture_models.h"
#include "perception/model_files.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kPublished = {"front", "front-left", "front-right", "left",
                                             "right", "back-left",  "back-right",  "back"};

class PerceiverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(DOAC_BINARY_DIR) / "perceiver_test" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }

  // Expects MakePerceiver to throw a doac::Error whose one-line message
  // contains `part`.
  static void ExpectLoadError(const PerceptionOptions& o, const std::string& part) {
    try {
      MakePerceiver(o);
      ADD_FAILURE() << "no error, expected " << part;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }

  fs::path dir_;
};

TEST_F(PerceiverTest, FixedDetectorBoxesMapBackToFramePixels) {
  // 1280x720 frame at 640: gain 0.5, 140 px of padding above.
  WriteFixedDetector(P("det.pt"),
                     {{320, 320, 100, 50, 1, 0.9f},  // centre of the input
                      {320, 320, 100, 50, 1, 0.5f},  // duplicate: NMS drops it
                      {600, 150, 200, 40, 0, 0.6f},  // reaches past the right edge
                      {10, 10, 10, 10, 0, 0.2f}},    // below the threshold
                     {"zebra", "giraffe"}, 640);
  PerceptionOptions o;
  o.detector_path = P("det.pt");
  o.precision = "fp32";  // exact values: auto may run the detector in bf16 (AMX)
  auto p = MakePerceiver(o);
  EXPECT_EQ(p->DetClasses(), (std::vector<std::string>{"zebra", "giraffe"}));
  EXPECT_FALSE(p->HasPose());
  const cv::Mat frame(720, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  const auto d = p->Process(frame);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].cls, 1);
  EXPECT_FLOAT_EQ(d[0].conf, 0.9f);
  EXPECT_FLOAT_EQ(d[0].box.x1, 540);
  EXPECT_FLOAT_EQ(d[0].box.y1, 310);
  EXPECT_FLOAT_EQ(d[0].box.x2, 740);
  EXPECT_FLOAT_EQ(d[0].box.y2, 410);
  EXPECT_FALSE(d[0].pose.has_value());
  EXPECT_FLOAT_EQ(d[1].box.x1, 1000);  // (500 - 0) / 0.5
  EXPECT_FLOAT_EQ(d[1].box.x2, 1280);  // 1400 clipped
  EXPECT_FLOAT_EQ(d[1].box.y1, 0);     // (130 - 140) / 0.5 clipped
  EXPECT_FLOAT_EQ(d[1].box.y2, 60);    // (170 - 140) / 0.5
}

TEST_F(PerceiverTest, ClassFilterByNameOrId) {
  WriteFixedDetector(P("det.pt"), {{100, 300, 50, 50, 0, 0.9f}, {400, 300, 50, 50, 1, 0.8f}},
                     {"zebra", "giraffe"}, 640);
  PerceptionOptions o;
  o.detector_path = P("det.pt");
  o.classes = {"Giraffe"};
  const cv::Mat frame(640, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  auto d = MakePerceiver(o)->Process(frame);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].cls, 1);
  o.classes = {"0"};
  d = MakePerceiver(o)->Process(frame);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].cls, 0);
  o.classes = {"lion"};
  ExpectLoadError(o, "--classes lion");
}

TEST_F(PerceiverTest, PoseFromPublishedClassOrderWithExtraClass) {
  WriteFixedDetector(P("det.pt"), {{320, 320, 100, 100, 0, 0.9f}}, {"zebra"}, 640);
  std::vector<std::string> names = kPublished;
  names.push_back("occluded");
  // Model index 4 is "right"; "occluded" is dropped and the rest renormalised.
  WriteFixedPoseClassifier(P("pose.pt"), {0, 0, 0, 0, 3, 0, 0, 0, 5}, names, {"occluded"});
  PerceptionOptions o;
  o.detector_path = P("det.pt");
  o.pose_path = P("pose.pt");
  auto p = MakePerceiver(o);
  EXPECT_TRUE(p->HasPose());
  const auto d = p->Process(cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90)));
  ASSERT_EQ(d.size(), 1u);
  ASSERT_TRUE(d[0].pose.has_value());
  EXPECT_EQ(ArgMax(*d[0].pose), Pose::kRight);
  const float e3 = std::exp(3.f);
  EXPECT_NEAR((*d[0].pose)[static_cast<int>(Pose::kRight)], e3 / (e3 + 7), 1e-5);
}

TEST_F(PerceiverTest, SidecarMetadataIsRead) {
  WriteFixedDetector(P("det.pt"), {{320, 320, 100, 100, 0, 0.9f}}, {"zebra"}, 640);
  WriteFixedPoseClassifier(P("pose.pt"), {0, 4, 0, 0, 0, 0, 0, 0}, kPublished, {}, 224,
                           /*sidecar_json=*/true);
  ASSERT_TRUE(fs::exists(P("pose.pt.json")));
  PerceptionOptions o;
  o.detector_path = P("det.pt");
  o.pose_path = P("pose.pt");
  const auto d = MakePerceiver(o)->Process(cv::Mat(640, 640, CV_8UC3, cv::Scalar(0, 0, 0)));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(ArgMax(*d[0].pose), Pose::kFrontLeft);
  // Without the sidecar the model is refused, never guessed.
  fs::remove(P("pose.pt.json"));
  ExpectLoadError(o, "no class names");
}

// A classifier that looks at its crops: logit 0 (front) = 10 * mean red,
// logit 1 (front-left) = 10 * mean green, the rest 0; inputs are
// unnormalised (mean 0, std 1) so the means are plain 0..1 values.
void WriteColourClassifier(const std::string& path) {
  torch::jit::Module m("ColourPose");
  m.define(R"JIT(
def forward(self, x):
    r = x[:, 0].mean([1, 2]) * 10.0
    g = x[:, 1].mean([1, 2]) * 10.0
    z = torch.zeros([x.size(0), 6], dtype=x.dtype)
    return torch.cat([r.unsqueeze(1), g.unsqueeze(1), z], 1)
)JIT");
  PoseModelInfo info;
  info.class_names = {"front", "front-left", "left",  "back-left",
                      "back",  "back-right", "right", "front-right"};
  info.input_size = 32;
  info.mean = {0, 0, 0};
  info.std = {1, 1, 1};
  SaveModule(m, path, {{"doac.json", PoseMetaJson(info)}});
}

TEST_F(PerceiverTest, EachBoxIsClassifiedOnItsOwnFullResolutionCrop) {
  // 1280x640 frame: red animal on the left, green one on the right.
  cv::Mat frame(640, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  frame(cv::Rect(100, 200, 200, 200)).setTo(cv::Scalar(0, 0, 255));
  frame(cv::Rect(900, 200, 200, 200)).setTo(cv::Scalar(0, 255, 0));
  // Input boxes (gain 0.5, 160 px padding above): the two squares.
  WriteFixedDetector(P("det.pt"), {{100, 310, 100, 100, 0, 0.9f}, {500, 310, 100, 100, 0, 0.8f}},
                     {"zebra"}, 640);
  WriteColourClassifier(P("pose.pt"));
  PerceptionOptions o;
  o.detector_path = P("det.pt");
  o.pose_path = P("pose.pt");
  const auto d = MakePerceiver(o)->Process(frame);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(ArgMax(*d[0].pose), Pose::kFront);      // red
  EXPECT_EQ(ArgMax(*d[1].pose), Pose::kFrontLeft);  // green
}

TEST_F(PerceiverTest, MaxPoseCropsClassifiesTheLargestBoxes) {
  WriteFixedDetector(P("det.pt"), {{100, 320, 20, 20, 0, 0.9f}, {400, 320, 80, 80, 0, 0.8f}},
                     {"zebra"}, 640);
  WriteFixedPoseClassifier(P("pose.pt"), {0, 0, 0, 0, 0, 0, 0, 1}, kPublished);
  PerceptionOptions o;
  o.detector_path = P("det.pt");
  o.pose_path = P("pose.pt");
  o.max_pose_crops = 1;
  const auto d = MakePerceiver(o)->Process(cv::Mat(640, 640, CV_8UC3, cv::Scalar(0, 0, 0)));
  ASSERT_EQ(d.size(), 2u);
  EXPECT_FALSE(d[0].pose.has_value());
  EXPECT_TRUE(d[1].pose.has_value());
}

TEST_F(PerceiverTest, RedBlobDetectorFindsAMovingAnimal) {
  WriteRedBlobDetector(P("blob.pt"), {"zebra"}, 320);
  PerceptionOptions o;
  o.detector_path = P("blob.pt");
  o.precision = "fp32";  // exact boxes: auto may run the detector in bf16 (AMX)
  auto p = MakePerceiver(o);
  for (int x : {40, 300, 500}) {
    cv::Mat frame(360, 640, CV_8UC3, cv::Scalar(60, 140, 60));
    frame(cv::Rect(x, 100, 80, 60)).setTo(cv::Scalar(20, 20, 230));
    const auto d = p->Process(frame);
    ASSERT_EQ(d.size(), 1u) << x;
    EXPECT_NEAR(d[0].box.x1, x, 2.5);
    EXPECT_NEAR(d[0].box.x2, x + 80, 2.5);
    EXPECT_NEAR(d[0].box.y1, 100, 2.5);
    EXPECT_NEAR(d[0].box.y2, 160, 2.5);
  }
  EXPECT_TRUE(p->Process(cv::Mat(360, 640, CV_8UC3, cv::Scalar(60, 140, 60))).empty());
}

TEST_F(PerceiverTest, TiledInferenceFindsWhatTheWholeFrameMisses) {
  // The blob detector at 320 sees a 2 px animal in a 1920x1080 frame as a
  // third of an input pixel (bilinear sampling at 6k+2.5 misses it); tiles at
  // native resolution see it.
  WriteRedBlobDetector(P("blob.pt"), {"zebra"}, 320);
  cv::Mat frame(1080, 1920, CV_8UC3, cv::Scalar(60, 140, 60));
  frame(cv::Rect(1504, 700, 2, 2)).setTo(cv::Scalar(20, 20, 230));
  PerceptionOptions o;
  o.detector_path = P("blob.pt");
  EXPECT_TRUE(MakePerceiver(o)->Process(frame).empty());
  o.tiled = true;
  const auto d = MakePerceiver(o)->Process(frame);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].box.cx(), 1505, 0.5);
  EXPECT_NEAR(d[0].box.cy(), 701, 0.5);
}

TEST_F(PerceiverTest, StageTimesAddUp) {
  WriteFixedDetector(P("det.pt"), {{320, 320, 100, 100, 0, 0.9f}}, {"zebra"}, 640);
  WriteFixedPoseClassifier(P("pose.pt"), {0, 0, 0, 0, 0, 0, 0, 1}, kPublished);
  PerceptionOptions o;
  o.detector_path = P("det.pt");
  o.pose_path = P("pose.pt");
  StageTimes t;
  MakePerceiver(o)->ProcessTimed(cv::Mat(640, 640, CV_8UC3, cv::Scalar(0, 0, 0)), &t);
  EXPECT_GT(t.preprocess_ms, 0);
  EXPECT_GT(t.pose_ms, 0);
  EXPECT_GE(t.total_ms, t.preprocess_ms + t.detector_ms + t.nms_ms + t.pose_ms - 1e-6);
}

TEST_F(PerceiverTest, BadModelFilesFailWithOneLineNamingTheFile) {
  PerceptionOptions o;
  o.detector_path = P("missing.pt");
  ExpectLoadError(o, P("missing.pt") + ": cannot open model file");
  { std::ofstream(P("text.pt")) << "hello"; }
  o.detector_path = P("text.pt");
  ExpectLoadError(o, P("text.pt") + ": not a TorchScript file");
  // A classifier given as the detector: wrong output shape.
  WriteFixedPoseClassifier(P("pose.pt"), {0, 0, 0, 0, 0, 0, 0, 1}, kPublished);
  o.detector_path = P("pose.pt");
  ExpectLoadError(o, P("pose.pt") + ": output shape [1, 8]");
  // A detector given as the classifier: no class names in it.
  WriteFixedDetector(P("det.pt"), {}, {"zebra"}, 640);
  o.detector_path = P("det.pt");
  o.pose_path = P("det.pt");
  ExpectLoadError(o, P("det.pt") + ": no class names");
  // Names that are not poses.
  WriteFixedPoseClassifier(P("bad_names.pt"), {0, 0}, {"cat", "dog"});
  o.pose_path = P("bad_names.pt");
  ExpectLoadError(o, "unknown pose class \"cat\"");
  // Names and logits disagree.
  torch::jit::Module m("Short");
  m.define("def forward(self, x):\n    return torch.zeros([x.size(0), 5])\n");
  PoseModelInfo info;
  info.class_names = kPublished;
  SaveModule(m, P("short.pt"), {{"doac.json", PoseMetaJson(info)}});
  o.pose_path = P("short.pt");
  ExpectLoadError(o, "expected [1,8]");
  o.pose_path = "";
  o.device = "tpu";
  ExpectLoadError(o, "--device tpu");
}

}  // namespace
}  // namespace doac

namespace doac {
namespace {

TEST_F(PerceiverTest, RandomYolo11LoadsWithTheExportContract) {
  WriteRandomYolo11(P("y11n.torchscript"), 'n', {"zebra", "giraffe"}, 128);
  PerceptionOptions o;
  o.detector_path = P("y11n.torchscript");
  // Random weights score nothing reliably: keep every box, so the decoded
  // output (cx, cy, w, h -> frame pixels) is checked on real boxes.
  o.conf_threshold = 0.f;
  o.max_det = 50;
  auto p = MakePerceiver(o);
  EXPECT_EQ(p->DetClasses().size(), 2u);
  cv::Mat frame(240, 320, CV_8UC3);
  cv::randu(frame, 0, 255);
  const std::vector<Detection> dets = p->Process(frame);
  ASSERT_FALSE(dets.empty());
  EXPECT_LE(dets.size(), 50u);
  for (const Detection& d : dets) {  // every box lies in the frame, a class of the model
    EXPECT_GE(d.box.x1, 0);
    EXPECT_GE(d.box.y1, 0);
    EXPECT_LE(d.box.x2, 320);
    EXPECT_LE(d.box.y2, 240);
    EXPECT_LE(d.box.x1, d.box.x2);
    EXPECT_GE(d.cls, 0);
    EXPECT_LT(d.cls, 2);
  }
  EXPECT_THROW(WriteRandomYolo11(P("bad.pt"), 'q', {"a"}, 128), Error);
}

}  // namespace
}  // namespace doac

namespace doac {
namespace {

TEST_F(PerceiverTest, RandomYolo11WithBoxesDetectsItsBoxesAndStagesSplitAsProcess) {
  // Two boxes in the 128 px input; a 256x128 frame letterboxes with scale 0.5
  // and 32 px of padding above and below.
  WriteRandomYolo11WithBoxes(P("boxes.torchscript"), 'n', {"zebra"},
                             {{40, 64, 20, 10, 0, 0.9f}, {90, 70, 16, 12, 0, 0.8f}}, 128);
  WriteRandomVitClassifier(P("vit.pt"), 0, /*depth=*/1, /*input_size=*/28);
  PerceptionOptions o;
  o.detector_path = P("boxes.torchscript");
  o.pose_path = P("vit.pt");
  auto p = MakePerceiver(o);
  cv::Mat frame(128, 256, CV_8UC3);
  cv::randu(frame, 0, 255);
  const std::vector<Detection> dets = p->Process(frame);
  ASSERT_EQ(dets.size(), 2u);
  EXPECT_NEAR(dets[0].box.x1, (40 - 10) * 2, 1e-3);
  EXPECT_NEAR(dets[0].box.y1, (64 - 5 - 32) * 2, 1e-3);
  EXPECT_NEAR(dets[1].box.x2, (90 + 8) * 2, 1e-3);
  EXPECT_TRUE(dets[0].pose.has_value());
  EXPECT_TRUE(dets[1].pose.has_value());
  // Detect then AddPoses gives what Process gives.
  StageTimes t;
  std::vector<Detection> staged = p->Detect(frame, &t);
  ASSERT_EQ(staged.size(), 2u);
  EXPECT_FALSE(staged[0].pose.has_value());
  EXPECT_GT(t.detector_ms, 0);
  p->AddPoses(frame, &staged, &t);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_TRUE(staged[i].pose.has_value());
    for (int k = 0; k < 8; ++k) EXPECT_NEAR((*staged[i].pose)[k], (*dets[i].pose)[k], 1e-5);
  }
  EXPECT_GT(t.pose_ms, 0);
  EXPECT_THROW(WriteRandomYolo11WithBoxes(P("none.pt"), 'n', {"a"}, {}, 128), Error);
}

}  // namespace
}  // namespace doac
