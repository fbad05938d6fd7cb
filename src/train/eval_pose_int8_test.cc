// `doac eval-pose --compare-int8` end to end on a tiny random DINOv2
// checkpoint: labelled crops and random crops of unlabelled images.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "perception/fixture_models.h"
#include "train/train_pose.h"
#include "train/train_test_util.h"

namespace doac {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;

// The agreement block is present and its fields fit together.
void ExpectConsistent(const Json& a, int crops, int batch) {
  for (const char* k : {"crops", "agree", "agreement", "max_prob_diff", "mean_prob_diff",
                        "f32_ms_per_crop", "int8_ms_per_crop", "batch"}) {
    ASSERT_TRUE(a.contains(k)) << k << " in " << a.dump();
  }
  EXPECT_EQ(a["crops"].get<int>(), crops);
  EXPECT_EQ(a["batch"].get<int>(), batch);
  const int agree = a["agree"].get<int>();
  EXPECT_GE(agree, 0);
  EXPECT_LE(agree, crops);
  EXPECT_DOUBLE_EQ(a["agreement"].get<double>(), static_cast<double>(agree) / crops);
  const double mx = a["max_prob_diff"].get<double>(), mean = a["mean_prob_diff"].get<double>();
  EXPECT_GT(mean, 0);  // int8 really ran: probabilities move a little
  EXPECT_LE(mean, mx);
  EXPECT_LE(mx, 1.0);
  EXPECT_GT(a["f32_ms_per_crop"].get<double>(), 0);
  EXPECT_GT(a["int8_ms_per_crop"].get<double>(), 0);
}

std::string Model(const std::string& dir) {
  const std::string path = dir + "/pose.pth";
  WriteRandomVitCheckpoint(path, /*seed=*/71, /*depth=*/1);
  return path;
}

TEST(EvalPoseInt8Test, LabelledCropsReportAgreementBesideAccuracy) {
  const std::string dir = FreshDir("eval_int8_labelled");
  EvalPoseOptions o;
  o.model = Model(dir);
  o.data = testing::WriteSyntheticDataset(dir + "/data", /*n_per_class=*/2, /*seed=*/3);
  o.out = dir + "/report";
  o.batch = 5;
  o.progress = false;
  o.compare_int8 = true;
  const EvalPoseSummary s = EvalPose(o);
  EXPECT_EQ(s.images, 16);
  ASSERT_TRUE(s.compared_int8);
  EXPECT_EQ(s.int8.crops, 16);
  EXPECT_GE(s.int8.int8_accuracy, 0);
  EXPECT_NE(s.markdown.find("## int8 vs float32"), std::string::npos);
  EXPECT_NE(s.markdown.find("top-1 agreement"), std::string::npos);
  const Json r = Json::parse(ReadFile(o.out + "/report.json"));
  ASSERT_TRUE(r.contains("int8_agreement"));
  ExpectConsistent(r["int8_agreement"], 16, 5);
  EXPECT_DOUBLE_EQ(r["int8_agreement"]["int8_accuracy"].get<double>(), s.int8.int8_accuracy);
  EXPECT_TRUE(r.contains("accuracy"));  // the usual report is still there
  EXPECT_NE(ReadFile(o.out + "/report.md").find("## int8 vs float32"), std::string::npos);
  EXPECT_TRUE(fs::exists(o.out + "/confusion.png"));

  // Without the flag: no agreement block.
  o.compare_int8 = false;
  o.out = dir + "/plain";
  EXPECT_FALSE(EvalPose(o).compared_int8);
  EXPECT_FALSE(Json::parse(ReadFile(o.out + "/report.json")).contains("int8_agreement"));
}

TEST(EvalPoseInt8Test, RandomCropsOfUnlabelledImages) {
  const std::string dir = FreshDir("eval_int8_images");
  fs::create_directories(dir + "/frames");
  for (int i = 0; i < 2; ++i) {
    cv::Mat img(300 + 100 * i, 400, CV_8UC3);
    cv::randu(img, 0, 255);
    cv::imwrite(dir + "/frames/f" + std::to_string(i) + ".png", img);
  }
  EvalPoseOptions o;
  o.model = Model(dir);
  o.images = dir + "/frames";
  o.crops = 7;
  o.batch = 3;
  o.seed = 5;
  o.out = dir + "/report";
  o.progress = false;
  o.compare_int8 = true;
  const EvalPoseSummary s = EvalPose(o);
  EXPECT_EQ(s.images, 7);
  const Json r = Json::parse(ReadFile(o.out + "/report.json"));
  ExpectConsistent(r["int8_agreement"], 7, 3);
  EXPECT_EQ(r["crops"].get<int>(), 7);
  EXPECT_EQ(r["seed"].get<int>(), 5);
  EXPECT_EQ(r["images"].get<std::string>(), o.images);
  EXPECT_NE(ReadFile(o.out + "/report.md").find("top-1 agreement"), std::string::npos);
  EXPECT_FALSE(fs::exists(o.out + "/confusion.png"));  // no labels, no confusion
  // Same seed, same crops: the same agreement.
  o.out.clear();
  const EvalPoseSummary s2 = EvalPose(o);
  EXPECT_EQ(s2.int8.agree, s.int8.agree);
  EXPECT_DOUBLE_EQ(s2.int8.max_prob_diff, s.int8.max_prob_diff);
}

TEST(EvalPoseInt8Test, BadCombinationsAreOneLineErrors) {
  const std::string dir = FreshDir("eval_int8_errors");
  WriteRandomVitClassifier(dir + "/pose.pt", /*seed=*/72, /*depth=*/1);
  fs::create_directories(dir + "/frames");
  cv::imwrite(dir + "/frames/a.png", cv::Mat(64, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  auto error_of = [](const EvalPoseOptions& o) -> std::string {
    try {
      EvalPose(o);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EvalPoseOptions o;
  o.progress = false;
  o.model = dir + "/pose.pt";
  o.images = dir + "/frames";
  o.compare_int8 = true;
  std::string msg = error_of(o);  // TorchScript has no int8 path
  EXPECT_NE(msg.find(o.model), std::string::npos) << msg;
  EXPECT_NE(msg.find(".pth"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  o.model = Model(dir);
  o.compare_int8 = false;  // unlabelled crops need the comparison
  EXPECT_NE(error_of(o).find("--images"), std::string::npos);
  o.compare_int8 = true;
  o.data = dir + "/frames";
  EXPECT_NE(error_of(o).find("--images"), std::string::npos);
  o.data.clear();
  o.images = dir + "/nothing";
  EXPECT_NE(error_of(o).find(o.images), std::string::npos);
}

}  // namespace
}  // namespace doac
