#include "identify/lnbnn.h"

#include <gtest/gtest.h>

#include "identify/root_sift.h"
#include "identify/union_find.h"

namespace doac {
namespace {

// Three photos with one keypoint each; what the neighbours are is given.
void Fill(Gallery* g) {
  for (const char* ind : {"a", "a", "b"}) {
    Features f;
    f.keypoints.resize(1);
    f.descriptors = cv::Mat::zeros(1, 128, CV_32F);
    g->Add({ind, ind, FlankGroup::kLeft, f});
  }
  g->Build();
}

TEST(LnbnnTest, EachIndividualGetsNormaliserMinusItsNearestDistance) {
  Gallery g(GalleryConfig{});
  Fill(&g);
  // k = 2: neighbours a (0.1), a (0.2), normaliser b (0.5).
  const std::vector<std::vector<Neighbour>> hits = {{{0, 0, 0.1f}, {1, 0, 0.2f}, {2, 0, 0.5f}},
                                                    // a (0.3), b (0.4), normaliser a (0.6)
                                                    {{1, 0, 0.3f}, {2, 0, 0.4f}, {0, 0, 0.6f}}};
  const auto s = LnbnnScores(g, hits, 2);
  ASSERT_EQ(s.size(), 2u);
  // a: only its best per descriptor: (0.5 - 0.1) + (0.6 - 0.3).
  EXPECT_NEAR(s.at("a").score, 0.4 + 0.3, 1e-6);
  EXPECT_EQ(s.at("a").matches.size(), 2u);
  EXPECT_NEAR(s.at("b").score, 0.6 - 0.4, 1e-6);
  // Excluding a: the first descriptor has only b left (no normaliser), the
  // second b (0.4) with nothing beyond it either.
  EXPECT_TRUE(LnbnnScores(g, hits, 2, "a").empty());
}

TEST(LnbnnTest, RootSiftRowsHaveUnitNorm) {
  cv::Mat d(2, 128, CV_32F);
  cv::randu(d, 0, 255);
  ToRootSift(&d);
  for (int r = 0; r < d.rows; ++r) EXPECT_NEAR(cv::norm(d.row(r)), 1.0, 1e-4);
}

TEST(UnionFindTest, MergesTransitivelyAndNamesSetsBySmallestMember) {
  UnionFind uf;
  uf.Add("m/5");
  uf.Union("m/3", "m/9");
  uf.Union("m/9", "m/1");
  EXPECT_EQ(uf.Find("m/3"), "m/1");
  const auto sets = uf.Sets();
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0], (std::vector<std::string>{"m/1", "m/3", "m/9"}));
  EXPECT_EQ(sets[1], (std::vector<std::string>{"m/5"}));
}

}  // namespace
}  // namespace doac
