// --pose-int8 through the loaders: the native .pth backend runs in int8, a
// TorchScript pose file is refused with one line naming it, and bf16 + int8
// are refused.
#include <gtest/gtest.h>
#include <torch/script.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.h"
#include "perception/fixture_models.h"
#include "perception/perceiver.h"
#include "perception/pose_backend.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

class PoseInt8Test : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(DOAC_BINARY_DIR) / "pose_int8_test" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }

  static RuntimeOptions Rt(bool int8) {
    RuntimeOptions rt;
    rt.warmup = 0;
    rt.pose_int8 = int8;
    return rt;
  }

  // `f` throws a doac::Error of one line that contains every one of `parts`.
  template <typename F>
  static void ExpectOneLineError(F f, const std::vector<std::string>& parts) {
    try {
      f();
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      const std::string msg = e.what();
      for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }

  fs::path dir_;
};

TEST_F(PoseInt8Test, CheckpointRunsInInt8CloseToFloat) {
  WriteRandomVitCheckpoint(P("pose.pth"), /*seed=*/61, /*depth=*/1);
  auto f32 = LoadPoseBackend(P("pose.pth"), Rt(false));
  auto int8 = LoadPoseBackend(P("pose.pth"), Rt(true));
  EXPECT_EQ(int8->info().class_names, f32->info().class_names);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({4, 3, 224, 224});
  const torch::Tensor a = f32->Logits(x), b = int8->Logits(x);
  ASSERT_EQ(a.sizes(), b.sizes());
  const double diff = (a - b).abs().max().item<double>();
  EXPECT_GT(diff, 1e-5);  // the flag reached the model
  EXPECT_LT(diff, 0.05 * a.abs().max().item<double>());
}

TEST_F(PoseInt8Test, TorchScriptPoseIsRefusedNamingTheFile) {
  WriteRandomVitClassifier(P("pose.pt"), /*seed=*/62, /*depth=*/1);
  ExpectOneLineError([&] { LoadPoseBackend(P("pose.pt"), Rt(true)); },
                     {P("pose.pt"), "--pose-int8", ".pth checkpoint"});
  // The same through the perceiver (PerceptionOptions::pose_int8).
  WriteFixedDetector(P("det.pt"), {}, {"zebra"});
  PerceptionOptions o;
  o.detector_path = P("det.pt");
  o.pose_path = P("pose.pt");
  o.warmup = 0;
  o.pose_int8 = true;
  ExpectOneLineError([&] { MakePerceiver(o); }, {P("pose.pt"), "--pose-int8", ".pth"});
  o.pose_int8 = false;
  EXPECT_TRUE(MakePerceiver(o)->HasPose());
}

TEST_F(PoseInt8Test, Bf16AndInt8ExcludeEachOther) {
  WriteRandomVitCheckpoint(P("pose.pth"), /*seed=*/63, /*depth=*/1);
  setenv("DOAC_NATIVE_BF16", "1", 1);
  ExpectOneLineError([&] { LoadPoseBackend(P("pose.pth"), Rt(true)); },
                     {P("pose.pth"), "--pose-int8", "DOAC_NATIVE_BF16"});
  unsetenv("DOAC_NATIVE_BF16");
  EXPECT_NE(LoadPoseBackend(P("pose.pth"), Rt(true)), nullptr);
  RuntimeOptions both = Rt(true);
  both.pose_bf16 = true;
  ExpectOneLineError([&] { LoadPoseBackend(P("pose.pth"), both); },
                     {P("pose.pth"), "--pose-int8", "--pose-bf16"});
}

TEST_F(PoseInt8Test, Bf16FlagIsTheEnvironmentSwitchAndNeedsACheckpoint) {
  WriteRandomVitCheckpoint(P("pose.pth"), /*seed=*/64, /*depth=*/1);
  const torch::Tensor x = torch::randn({2, 3, 28, 28});
  RuntimeOptions f32 = Rt(false);
  RuntimeOptions bf16 = Rt(false);
  bf16.pose_bf16 = true;
  const torch::Tensor a = LoadPoseBackend(P("pose.pth"), f32)->Logits(x);
  const torch::Tensor b = LoadPoseBackend(P("pose.pth"), bf16)->Logits(x);
  setenv("DOAC_NATIVE_BF16", "1", 1);
  const torch::Tensor c = LoadPoseBackend(P("pose.pth"), f32)->Logits(x);
  unsetenv("DOAC_NATIVE_BF16");
  EXPECT_TRUE(torch::equal(b, c)) << "the flag and the variable are one switch";
  EXPECT_FALSE(torch::equal(a, b)) << "bf16 GEMMs round differently from float32";
  EXPECT_LT((a - b).abs().max().item<float>(), 0.5f);
  WriteRandomVitClassifier(P("pose.pt"), 0, 1, 28);
  ExpectOneLineError([&] { LoadPoseBackend(P("pose.pt"), bf16); },
                     {P("pose.pt"), "--pose-bf16", ".pth"});
}

}  // namespace
}  // namespace doac
