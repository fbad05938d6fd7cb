// The appearance service on real giraffes (identify/test_photos.h): a new
// individual's crop is found among the earlier individuals' captures of the
// same flank, never among another flank's, and verdicts arrive when due.
#include "identify/appearance_service.h"

#include <gtest/gtest.h>

#include <chrono>

#include "identify/test_photos.h"

namespace doac {
namespace {

using test::GiraffeBoxes;
using test::HerdPhoto;

cv::Mat Capture(int giraffe) { return HerdPhoto()(GiraffeBoxes()[giraffe]).clone(); }

// Giraffe `g` on another pass: turned, farther, JPEG-compressed.
cv::Mat SecondPass(int g) {
  return test::Jpeg(test::Viewed(HerdPhoto(), GiraffeBoxes()[g], 10, 0.8), 60);
}

AppearanceQuery Question(int individual, Pose flank, std::vector<int> candidates) {
  AppearanceQuery q;
  q.individual = individual;
  q.flank = flank;
  q.candidates = std::move(candidates);
  return q;
}

AppearanceServiceConfig SimConfig() {
  AppearanceServiceConfig c;
  c.sim_latency_s = 0.5;
  return c;
}

// Individuals 1-3: the three giraffes' left flanks. Individual 4: giraffe
// 0's photo again, but filed as a right flank.
void AddHerd(AppearanceService* s) {
  for (int g = 0; g < 3; ++g) s->AddReference(g + 1, Pose::kLeft, Capture(g));
  s->AddReference(4, Pose::kRight, Capture(0));
}

TEST(AppearanceService, FindsTheEarlierIndividualOfTheSameFlankWhenDue) {
  ASSERT_FALSE(HerdPhoto().empty()) << "shared/data/aerial/mixed_herd6.jpg is missing";
  AppearanceService s(SimConfig());
  AddHerd(&s);
  ASSERT_TRUE(s.Ask(Question(9, Pose::kFrontLeft, {1, 2, 3, 4}), SecondPass(0), 10.0));
  EXPECT_TRUE(s.Poll(10.49).empty());  // not due yet
  const std::vector<AppearanceVerdict> v = s.Poll(10.5);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].individual, 9);
  EXPECT_EQ(v[0].same_as, 1);
  EXPECT_EQ(v[0].flank, Pose::kFrontLeft);
  EXPECT_GE(v[0].inliers, 40);
  EXPECT_GE(v[0].score, 0.5);
  EXPECT_TRUE(s.Poll(11).empty());  // handed over once
  const AppearanceStats st = s.stats();
  EXPECT_EQ(st.references, 4);
  EXPECT_EQ(st.asked, 1);
  EXPECT_EQ(st.verdicts, 1);
}

TEST(AppearanceService, ALeftFlankIsNeverMatchedWithARightOneNorWithAnotherAnimal) {
  ASSERT_FALSE(HerdPhoto().empty());
  AppearanceService s(SimConfig());
  AddHerd(&s);
  // Giraffe 0's photo is there, but only as individual 4's right flank.
  ASSERT_TRUE(s.Ask(Question(9, Pose::kLeft, {4}), SecondPass(0), 0));
  // Another giraffe than the candidates.
  ASSERT_TRUE(s.Ask(Question(9, Pose::kLeft, {1, 2}), SecondPass(2), 0));
  EXPECT_TRUE(s.Poll(1).empty());
  EXPECT_EQ(s.stats().answered, 2);
  EXPECT_EQ(s.stats().verdicts, 0);
  // The same right-flank question finds individual 4.
  ASSERT_TRUE(s.Ask(Question(9, Pose::kRight, {1, 4}), SecondPass(0), 2));
  const std::vector<AppearanceVerdict> v = s.Poll(3);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].same_as, 4);
}

TEST(AppearanceService, BoundsQuestionsAndReferencesAndForgetsOnReset) {
  ASSERT_FALSE(HerdPhoto().empty());
  AppearanceServiceConfig c = SimConfig();
  c.check.max_pending = 1;
  c.check.max_references = 1;
  AppearanceService s(c);
  EXPECT_FALSE(s.WantsReference(1, Pose::kFront));  // no flank shows
  EXPECT_TRUE(s.WantsReference(1, Pose::kBackLeft));
  AddHerd(&s);
  EXPECT_FALSE(s.WantsReference(1, Pose::kLeft));
  EXPECT_TRUE(s.WantsReference(1, Pose::kRight));
  EXPECT_FALSE(s.Ask(Question(9, Pose::kLeft, {1}), cv::Mat(), 0));       // no pixels
  EXPECT_FALSE(s.Ask(Question(9, Pose::kFront, {1}), SecondPass(0), 0));  // no flank
  ASSERT_TRUE(s.Ask(Question(9, Pose::kLeft, {1}), SecondPass(0), 0));
  EXPECT_FALSE(s.CanAsk());
  EXPECT_FALSE(s.Ask(Question(8, Pose::kLeft, {1}), SecondPass(0), 0));
  EXPECT_EQ(s.stats().dropped, 3);
  EXPECT_EQ(s.Poll(1).size(), 1u);
  EXPECT_TRUE(s.CanAsk());
  s.Reset();
  EXPECT_TRUE(s.WantsReference(1, Pose::kLeft));
  ASSERT_TRUE(s.Ask(Question(9, Pose::kLeft, {1}), SecondPass(0), 2));
  EXPECT_TRUE(s.Poll(3).empty());  // the references are gone
}

TEST(AppearanceService, InFlightPollNeverWaitsAndTheVerdictArrivesLater) {
  ASSERT_FALSE(HerdPhoto().empty());
  AppearanceService s(AppearanceServiceConfig{});  // live: no simulated latency
  AddHerd(&s);
  ASSERT_TRUE(s.Ask(Question(9, Pose::kLeft, {1, 2, 3}), SecondPass(0), 0));
  // Poll returns whatever is finished; poll until the verdict is in.
  std::vector<AppearanceVerdict> v;
  int polls = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (v.empty() && std::chrono::steady_clock::now() < deadline) {
    v = s.Poll(0);
    ++polls;
  }
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].same_as, 1);
  // Extraction and matching take milliseconds: the first polls came back
  // empty instead of waiting for them.
  EXPECT_GT(polls, 1);
}

}  // namespace
}  // namespace doac
