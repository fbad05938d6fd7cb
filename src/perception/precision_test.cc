// --precision: what auto picks per processor feature, the fixed load-time
// check set, the fallback to float32 when the check fails, and the record
// of the choice.
#include "core/precision.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.h"
#include "perception/cpu_features.h"
#include "perception/fixture_models.h"
#include "perception/perceiver.h"
#include "perception/pose_backend.h"
#include "perception/precision_check.h"
#include "perception/yolo_detector.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

class PrecisionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(DOAC_BINARY_DIR) / "precision_test" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// A pose "model" without weights: logits are per-class averages of the
// input's channels and quarters, so different crops give different top-1.
// `flip` rolls the classes by one, as a precision that changes every
// decision would.
class FakePose : public PoseBackend {
 public:
  explicit FakePose(bool flip) : flip_(flip) {
    info_.class_names = {"front", "front-left", "front-right", "left",
                         "right", "back-left",  "back-right",  "back"};
  }
  torch::Tensor Logits(const torch::Tensor& x) override {
    const int64_t h = x.size(2) / 2, w = x.size(3) / 2;
    std::vector<torch::Tensor> cols;
    for (int q = 0; q < 4; ++q) {
      const torch::Tensor part = x.narrow(2, (q / 2) * h, h).narrow(3, (q % 2) * w, w);
      const torch::Tensor m = part.mean({2, 3});  // [N, 3]
      cols.push_back(m.select(1, q % 3) - m.select(1, (q + 1) % 3));
      cols.push_back(m.select(1, (q + 2) % 3) * (q + 1) * 0.3);
    }
    torch::Tensor l = torch::stack(cols, 1);  // [N, 8]
    return flip_ ? l.roll(1, 1) : l;
  }
  const PoseModelInfo& info() const override { return info_; }

 private:
  bool flip_;
  PoseModelInfo info_;
};

TEST(CpuFeaturesTest, AutoPicksPerProcessorFeature) {
  struct Row {
    const char* flags;
    Precision pose, detector;
  };
  const Row rows[] = {
      {"sse4_2 avx2 fma", Precision::kFp32, Precision::kFp32},                       // AVX2
      {"avx2 avx512f avx512bw", Precision::kFp32, Precision::kFp32},                 // AVX-512
      {"avx2 avx512f avx512_vnni", Precision::kInt8, Precision::kFp32},              // + VNNI
      {"avx2 avx_vnni", Precision::kInt8, Precision::kFp32},                         // AVX-VNNI
      {"avx2 avx512f avx512_vnni avx512_bf16", Precision::kBf16, Precision::kFp32},  // Zen 4
      {"avx2 avx512f avx512_vnni avx512_bf16 amx_tile amx_bf16 amx_int8", Precision::kBf16,
       Precision::kBf16},  // Sapphire Rapids
  };
  for (const Row& r : rows) {
    const CpuFeatures f = CpuFeaturesFromFlags(r.flags);
    const AutoPrecisionPick p = AutoPrecision(f, /*on_cpu=*/true, /*native_pose=*/true);
    EXPECT_EQ(p.pose, r.pose) << r.flags;
    EXPECT_EQ(p.detector, r.detector) << r.flags;
    // TorchScript pose models have only float32; CUDA stays float32.
    EXPECT_EQ(AutoPrecision(f, true, false).pose, Precision::kFp32) << r.flags;
    EXPECT_EQ(AutoPrecision(f, false, true).pose, Precision::kFp32) << r.flags;
    EXPECT_EQ(AutoPrecision(f, false, true).detector, Precision::kFp32) << r.flags;
  }
  EXPECT_EQ(CpuFeaturesFromFlags("avx2 avx512f avx512_bf16").Summary(), "avx2 avx512f avx512_bf16");
  // This machine's features read the same twice (and never crash).
  EXPECT_EQ(DetectCpuFeatures().Summary(), DetectCpuFeatures().Summary());
}

TEST(PrecisionNamesTest, ParseAndJsonRoundTrip) {
  for (Precision p : {Precision::kAuto, Precision::kFp32, Precision::kBf16, Precision::kInt8})
    EXPECT_EQ(ParsePrecision(PrecisionName(p)), p);
  EXPECT_THROW(ParsePrecision("fp16"), Error);
  PrecisionReport r;
  r.requested = "auto";
  r.pose = "bf16";
  r.detector = "fp32";
  r.cpu = "avx2 avx512_bf16";
  r.auto_pose = "bf16";
  r.auto_detector = "fp32";
  r.checked = r.passed = true;
  r.pose_crops = 16;
  r.pose_agreement = 1;
  r.check_ms = 321;
  const Json j = PrecisionJson(r);
  EXPECT_EQ(j["pose"], "bf16");
  EXPECT_EQ(j["pose_agreement"], 1.0);
  const PrecisionReport back = PrecisionFromJson(j);
  EXPECT_EQ(PrecisionJson(back), j);
  EXPECT_TRUE(PrecisionJsonIfKnown(PrecisionReport{}).is_null());
}

TEST(PrecisionCheckTest, CheckInputsAreFixed) {
  const std::vector<cv::Mat> a = PrecisionCheckCrops(kPrecisionCheckCrops, kPrecisionCheckCropSize);
  const std::vector<cv::Mat> b = PrecisionCheckCrops(kPrecisionCheckCrops, kPrecisionCheckCropSize);
  ASSERT_EQ(a.size(), static_cast<size_t>(kPrecisionCheckCrops));
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(cv::norm(a[i], b[i], cv::NORM_INF), 0) << "crop " << i;
    if (i > 0) {
      EXPECT_GT(cv::norm(a[i], a[i - 1], cv::NORM_L1), 0) << "crops differ from each other";
    }
  }
  const auto fa = PrecisionCheckFrames(2, 640, 360), fb = PrecisionCheckFrames(2, 640, 360);
  for (size_t i = 0; i < fa.size(); ++i) EXPECT_EQ(cv::norm(fa[i], fb[i], cv::NORM_INF), 0);
  PoseModelInfo info;
  EXPECT_TRUE(torch::equal(PoseCheckBatch(info, 16, 112), PoseCheckBatch(info, 16, 112)));
}

TEST_F(PrecisionTest, CheckOnARealModelGivesTheSameResultTwice) {
  WriteRandomVitCheckpoint(P("pose.pth"), /*seed=*/71, /*depth=*/2);
  auto load = [&](Precision p) {
    RuntimeOptions rt;
    rt.warmup = 0;
    rt.pose_bf16_from_env = false;
    rt.pose_bf16 = p == Precision::kBf16;
    return LoadPoseBackend(P("pose.pth"), rt);
  };
  PrecisionReport r1, r2;
  testing::internal::CaptureStderr();
  auto m1 = SelectPoseBackend(Precision::kBf16, load, "pose.pth", &r1);
  auto m2 = SelectPoseBackend(Precision::kBf16, load, "pose.pth", &r2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_TRUE(r1.checked);
  EXPECT_EQ(r1.pose_crops, kPrecisionCheckCrops);
  EXPECT_GE(r1.pose_agreement, 0);
  EXPECT_EQ(r1.pose_agreement, r2.pose_agreement);
  EXPECT_EQ(r1.pose, r2.pose);
  EXPECT_EQ(r1.fallback, r2.fallback);
  EXPECT_EQ(r1.pose, r1.pose_agreement >= kPrecisionMinPoseAgreement ? "bf16" : "fp32");
  // The logits of the check crops themselves are the same twice.
  const torch::Tensor x = PoseCheckBatch(m1->info(), 4, kPrecisionCheckCropSize);
  EXPECT_TRUE(torch::equal(m1->Logits(x), m2->Logits(x)));
  (void)err;
}

TEST_F(PrecisionTest, AutoFallsBackToFloat32WhenTheCheckFails) {
  int loads = 0;
  auto load = [&](Precision p) -> std::unique_ptr<PoseBackend> {
    ++loads;
    return std::make_unique<FakePose>(/*flip=*/p != Precision::kFp32);
  };
  PrecisionReport r;
  testing::internal::CaptureStderr();
  std::unique_ptr<PoseBackend> m = SelectPoseBackend(Precision::kBf16, load, "fake.pth", &r);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(loads, 2);
  EXPECT_EQ(r.pose, "fp32");
  EXPECT_TRUE(r.checked);
  EXPECT_LT(r.pose_agreement, kPrecisionMinPoseAgreement);
  EXPECT_NE(r.fallback.find("pose bf16"), std::string::npos) << r.fallback;
  // One line on stderr naming the model and saying why.
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("fake.pth"), std::string::npos) << err;
  EXPECT_NE(err.find("float32"), std::string::npos) << err;
  EXPECT_NE(err.find("check crops"), std::string::npos) << err;
  // The model kept is the float32 one: it agrees with a fresh float32 load.
  const torch::Tensor x = PoseCheckBatch(m->info(), 8, 112);
  EXPECT_TRUE(torch::equal(m->Logits(x), FakePose(false).Logits(x)));
}

TEST_F(PrecisionTest, AutoKeepsTheFasterPathWhenItAgrees) {
  auto load = [&](Precision) -> std::unique_ptr<PoseBackend> {
    return std::make_unique<FakePose>(false);
  };
  PrecisionReport r;
  testing::internal::CaptureStderr();
  SelectPoseBackend(Precision::kInt8, load, "fake.pth", &r);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(r.pose, "int8");
  EXPECT_EQ(r.pose_agreement, 1.0);
  EXPECT_TRUE(r.fallback.empty());
  // A float32 pick loads once and checks nothing.
  PrecisionReport f;
  int loads = 0;
  SelectPoseBackend(
      Precision::kFp32,
      [&](Precision) -> std::unique_ptr<PoseBackend> {
        ++loads;
        return std::make_unique<FakePose>(false);
      },
      "fake.pth", &f);
  EXPECT_EQ(loads, 1);
  EXPECT_FALSE(f.checked);
  EXPECT_EQ(f.pose, "fp32");
}

TEST(PrecisionCheckTest, BoxesAgreeOnlyWithTheSameCountAndIou) {
  const RawDetection a{{0, 0, 100, 100}, 0.9f, 0};
  const RawDetection near{{1, 1, 101, 100}, 0.9f, 0};
  const RawDetection far{{30, 30, 130, 130}, 0.9f, 0};
  EXPECT_TRUE(CompareBoxes({{a}, {}}, {{near}, {}}).agree);
  EXPECT_GT(CompareBoxes({{a}}, {{near}}).min_iou, 0.9);
  EXPECT_FALSE(CompareBoxes({{a}}, {{far}}).agree);
  EXPECT_FALSE(CompareBoxes({{a}}, {{a, far}}).agree);
  EXPECT_FALSE(CompareBoxes({{a}}, {{}}).why.empty());
  EXPECT_EQ(CompareBoxes({{}}, {{}}).min_iou, -1);
}

TEST_F(PrecisionTest, DetectorCheckRunsBothPrecisionsOnTheCheckFrames) {
  WriteRedBlobDetector(P("blob.torchscript"), {"animal"}, 320);
  DetectorOptions d;
  d.path = P("blob.torchscript");
  auto load = [&](Precision p) {
    RuntimeOptions rt;
    rt.warmup = 1;
    rt.detector_bf16 = p == Precision::kBf16;
    return std::make_unique<YoloDetector>(d, rt);
  };
  PrecisionReport r;
  testing::internal::CaptureStderr();
  std::unique_ptr<YoloDetector> det = SelectDetector(Precision::kBf16, load, "blob", &r);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_TRUE(r.checked);
  EXPECT_EQ(r.detector_images, kPrecisionCheckFrames);
  EXPECT_GT(r.detector_boxes, 0) << "the check frames hold red animals for the blob detector";
  EXPECT_EQ(r.detector, r.detector_agree ? "bf16" : "fp32") << err;
  EXPECT_NE(det, nullptr);
}

TEST_F(PrecisionTest, PerceiverRecordsItsPrecision) {
  WriteRedBlobDetector(P("blob.torchscript"), {"animal"}, 320);
  WriteRandomVitCheckpoint(P("pose.pth"), /*seed=*/72, /*depth=*/1);
  PerceptionOptions o;
  o.detector_path = P("blob.torchscript");
  o.pose_path = P("pose.pth");
  o.warmup = 0;
  o.precision = "fp32";
  PrecisionReport r = MakePerceiver(o)->precision_report();
  EXPECT_EQ(r.requested, "fp32");
  EXPECT_EQ(r.pose, "fp32");
  EXPECT_EQ(r.detector, "fp32");
  EXPECT_FALSE(r.checked);
  o.precision = "int8";
  r = MakePerceiver(o)->precision_report();
  EXPECT_EQ(r.pose, "int8");
  EXPECT_EQ(r.detector, "fp32") << "the detector has no int8 path";
  o.precision = "auto";
  testing::internal::CaptureStderr();
  r = MakePerceiver(o)->precision_report();
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.requested, "auto");
  EXPECT_EQ(r.cpu, DetectCpuFeatures().Summary());
  const AutoPrecisionPick pick = AutoPrecision(DetectCpuFeatures(), true, true);
  EXPECT_EQ(r.auto_pose, PrecisionName(pick.pose));
  EXPECT_EQ(r.checked, pick.pose != Precision::kFp32 || pick.detector != Precision::kFp32);
  EXPECT_TRUE(r.pose == "fp32" || r.pose == r.auto_pose) << r.pose;
  // A TorchScript pose model: auto keeps it float32, without a check of it.
  WriteRandomVitClassifier(P("pose.pt"), 0, 1, 28);
  o.pose_path = P("pose.pt");
  r = MakePerceiver(o)->precision_report();
  EXPECT_EQ(r.pose, "fp32");
  EXPECT_EQ(r.auto_pose, "fp32");
}

TEST(RequestedPrecisionTest, OlderFlagsAreSpellingsOfPrecision) {
  unsetenv("DOAC_NATIVE_BF16");
  PerceptionOptions o;
  EXPECT_EQ(RequestedPrecision(o), Precision::kAuto);
  o.pose_int8 = true;
  EXPECT_EQ(RequestedPrecision(o), Precision::kInt8);
  o.precision = "int8";
  EXPECT_EQ(RequestedPrecision(o), Precision::kInt8);
  o.precision = "fp32";
  EXPECT_THROW(RequestedPrecision(o), Error);
  o = PerceptionOptions{};
  o.pose_bf16 = true;
  EXPECT_EQ(RequestedPrecision(o), Precision::kBf16);
  o.pose_int8 = true;
  EXPECT_THROW(RequestedPrecision(o), Error);
  o = PerceptionOptions{};
  setenv("DOAC_NATIVE_BF16", "1", 1);
  EXPECT_EQ(RequestedPrecision(o), Precision::kBf16);
  o.precision = "fp32";
  EXPECT_EQ(RequestedPrecision(o), Precision::kFp32) << "an explicit --precision wins";
  unsetenv("DOAC_NATIVE_BF16");
}

}  // namespace
}  // namespace doac
