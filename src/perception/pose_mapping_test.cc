#include "perception/pose_mapping.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/sanitize.h"

namespace doac {
namespace {

// The order the published checkpoint lists its classes in.
const std::vector<std::string> kPublished = {"front", "front-left", "front-right", "left",
                                             "right", "back-left",  "back-right",  "back"};

TEST(PoseMappingTest, MapsTheModelsOwnOrderOntoCanonicalPoses) {
  const PoseMapping m = BuildPoseMapping(kPublished, {}, "m.pt");
  ASSERT_EQ(m.num_logits(), 8);
  EXPECT_EQ(m.pose_of_logit[2], static_cast<int>(Pose::kFrontRight));
  EXPECT_EQ(m.pose_of_logit[7], static_cast<int>(Pose::kBack));
  // A big logit on model index 4 ("right") is canonical right.
  const float logits[8] = {0, 0, 0, 0, 10, 0, 0, 0};
  const PoseProbs p = LogitsToPoseProbs(logits, m);
  EXPECT_EQ(ArgMax(p), Pose::kRight);
  float sum = 0;
  for (float v : p) sum += v;
  EXPECT_NEAR(sum, 1.f, 1e-6);
  EXPECT_NEAR(p[static_cast<int>(Pose::kRight)], std::exp(10.f) / (std::exp(10.f) + 7), 1e-5);
}

TEST(PoseMappingTest, AcceptsOtherSpellings) {
  std::vector<std::string> names = {"Front", "Front_Left", "LEFT",  "back left",
                                    "back",  "back-right", "right", "front-right"};
  EXPECT_NO_THROW(BuildPoseMapping(names, {}, "m.pt"));
}

TEST(PoseMappingTest, ExtraClassesAreDroppedAndPosesRenormalised) {
  std::vector<std::string> names = kPublished;
  names.push_back("occluded");
  const PoseMapping m = BuildPoseMapping(names, {"occluded"}, "m.pt");
  EXPECT_EQ(m.pose_of_logit[8], -1);
  // "occluded" dominates the softmax, yet pose probabilities still sum to 1
  // and keep their ratios: left (model index 3) at e^2 vs 1 for the others.
  const float logits[9] = {0, 0, 0, 2, 0, 0, 0, 0, 20};
  const PoseProbs p = LogitsToPoseProbs(logits, m);
  float sum = 0;
  for (float v : p) sum += v;
  EXPECT_NEAR(sum, 1.f, 1e-6);
  EXPECT_NEAR(p[static_cast<int>(Pose::kLeft)], std::exp(2.f) / (std::exp(2.f) + 7), 1e-5);
}

// Abuse (issue 26): NaN logits used to come out as a uniform pose (1/8
// each), probabilities the sanitizer could not tell from an answer.
TEST(PoseMappingTest, NonFiniteLogitsAreNoPose) {
  const PoseMapping m = BuildPoseMapping(kPublished, {}, "m.pt");
  const float nan = std::nanf(""), inf = INFINITY;
  for (const float bad : {nan, inf, -inf}) {
    for (int at : {0, 3, 7}) {
      float logits[8] = {0, 1, 0, 2, 0, 0, 0, 0};
      logits[at] = bad;
      const PoseProbs p = LogitsToPoseProbs(logits, m);
      EXPECT_FALSE(PerceptionSanitizer::IsProbabilities(p)) << bad << " at " << at;
      for (float v : p) EXPECT_TRUE(std::isnan(v)) << bad << " at " << at;
    }
  }
  // An extra class's logit counts too (it is in the softmax).
  std::vector<std::string> names = kPublished;
  names.push_back("occluded");
  const PoseMapping extra = BuildPoseMapping(names, {"occluded"}, "m.pt");
  const float logits[9] = {0, 0, 0, 2, 0, 0, 0, 0, nan};
  EXPECT_FALSE(PerceptionSanitizer::IsProbabilities(LogitsToPoseProbs(logits, extra)));
  const float fine[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // a real uniform pose stays one
  EXPECT_TRUE(PerceptionSanitizer::IsProbabilities(LogitsToPoseProbs(fine, m)));
}

TEST(PoseMappingTest, RefusesUnknownDuplicateAndMissingNames) {
  std::vector<std::string> unknown = kPublished;
  unknown[0] = "sideways";
  EXPECT_THROW(BuildPoseMapping(unknown, {}, "m.pt"), Error);
  try {
    BuildPoseMapping(unknown, {}, "m.pt");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.pt: unknown pose class \"sideways\""),
              std::string::npos);
  }
  std::vector<std::string> dup = kPublished;
  dup[1] = "front";
  EXPECT_THROW(BuildPoseMapping(dup, {}, "m.pt"), Error);
  std::vector<std::string> missing(kPublished.begin(), kPublished.end() - 1);
  EXPECT_THROW(BuildPoseMapping(missing, {}, "m.pt"), Error);
  EXPECT_THROW(BuildPoseMapping(kPublished, {"occluded"}, "m.pt"), Error);
}

}  // namespace
}  // namespace doac
