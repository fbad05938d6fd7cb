// The matcher on real giraffes (identify/test_photos.h): the same animal is
// found again under the changes a second pass brings, different animals are
// not confused.
#include "identify/matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "identify/test_photos.h"

namespace doac {
namespace {

using test::GiraffeBoxes;
using test::GroundBoxes;
using test::HerdPhoto;

Features Feat(const cv::Mat& img) { return ExtractRootSift(img, {}, FeatureConfig{}, "test"); }

std::string Giraffe(int i) { return "giraffe-" + std::to_string(i); }

// Every giraffe but `skip` (-1: none) and the ground patches, in `flank`.
void FillGallery(Gallery* g, int skip, FlankGroup flank = FlankGroup::kLeft) {
  for (int i = 0; i < static_cast<int>(GiraffeBoxes().size()); ++i) {
    if (i == skip) continue;
    g->Add({Giraffe(i), Giraffe(i), flank, Feat(HerdPhoto()(GiraffeBoxes()[i]))});
  }
  for (size_t i = 0; i < GroundBoxes().size(); ++i) {
    const std::string n = "ground-" + std::to_string(i);
    g->Add({n, n, flank, Feat(HerdPhoto()(GroundBoxes()[i]))});
  }
  g->Build();
}

struct View {
  const char* name;
  double deg, scale, blur;
  int jpeg;
};
const View kViews[] = {{"rotated +15", 15, 1, 0, 0}, {"rotated -15", -15, 1, 0, 0},
                       {"rotated +7", 7, 1, 0, 0},   {"scaled 0.7", 0, 0.7, 0, 0},
                       {"scaled 1.4", 0, 1.4, 0, 0}, {"blurred 1.5 px", 0, 1, 1.5, 0},
                       {"JPEG 60", 0, 1, 0, 60},     {"all at once", 10, 0.8, 1.0, 60},
                       {"unchanged", 0, 1, 0, 0}};

cv::Mat Seen(const View& v, int giraffe) {
  cv::Mat img = test::Viewed(HerdPhoto(), GiraffeBoxes()[giraffe], v.deg, v.scale);
  if (v.blur > 0) img = test::Blurred(img, v.blur);
  if (v.jpeg > 0) img = test::Jpeg(img, v.jpeg);
  return img;
}

TEST(MatcherTest, SameGiraffeMatchesUnderRotationScaleBlurAndJpeg) {
  DOAC_NEED_HERD_PHOTO();
  Gallery g(GalleryConfig{});
  FillGallery(&g, -1);
  const MatcherConfig cfg;
  int fewest = 1 << 30;
  for (int i = 0; i < static_cast<int>(GiraffeBoxes().size()); ++i) {
    for (const View& v : kViews) {
      const std::vector<Match> m = Identify(g, Feat(Seen(v, i)), FlankGroup::kLeft, cfg, 3);
      ASSERT_FALSE(m.empty()) << Giraffe(i) << " " << v.name;
      EXPECT_EQ(m[0].individual, Giraffe(i)) << v.name;
      EXPECT_TRUE(m[0].verified) << Giraffe(i) << " " << v.name << ": " << m[0].inliers;
      EXPECT_GT(m[0].score, 0.9) << Giraffe(i) << " " << v.name;
      if (m.size() > 1) {
        EXPECT_FALSE(m[1].verified) << Giraffe(i) << " " << v.name;
      }
      fewest = std::min(fewest, m[0].inliers);
    }
  }
  std::printf("fewest inliers of a true match: %d (min_inliers %d)\n", fewest, cfg.min_inliers);
}

// Would fail for a matcher that gives every individual the same score: here
// the right answer is "none of them".
TEST(MatcherTest, DifferentGiraffesOfTheHerdDoNotMatch) {
  DOAC_NEED_HERD_PHOTO();
  const MatcherConfig cfg;
  int most = 0;
  double highest = 0;
  for (int i = 0; i < static_cast<int>(GiraffeBoxes().size()); ++i) {
    Gallery g(GalleryConfig{});
    FillGallery(&g, /*skip=*/i);
    for (const View& v : kViews) {
      const std::vector<Match> m = Identify(g, Feat(Seen(v, i)), FlankGroup::kLeft, cfg, 3);
      ASSERT_FALSE(m.empty());
      for (const Match& x : m) {
        EXPECT_FALSE(x.verified) << Giraffe(i) << " " << v.name << " matched " << x.individual
                                 << " with " << x.inliers << " inliers";
        EXPECT_LT(x.score, 0.1) << Giraffe(i) << " " << v.name << " vs " << x.individual;
        most = std::max(most, x.inliers);
        highest = std::max(highest, x.score);
      }
    }
  }
  std::printf("most inliers of a wrong match: %d, highest score %.3f\n", most, highest);
}

TEST(MatcherTest, LeftFlankIsNeverComparedWithRight) {
  DOAC_NEED_HERD_PHOTO();
  Gallery g(GalleryConfig{});
  FillGallery(&g, -1, FlankGroup::kRight);
  const Features q = Feat(Seen(kViews[0], 0));
  EXPECT_TRUE(Identify(g, q, FlankGroup::kLeft, MatcherConfig{}, 3).empty());
  // The same photo of unknown flank is compared with every group.
  const std::vector<Match> any = Identify(g, q, FlankGroup::kAny, MatcherConfig{}, 3);
  ASSERT_FALSE(any.empty());
  EXPECT_EQ(any[0].individual, Giraffe(0));
  EXPECT_TRUE(any[0].verified);
}

TEST(MatcherTest, ExcludedIndividualIsLeftOut) {
  DOAC_NEED_HERD_PHOTO();
  Gallery g(GalleryConfig{});
  FillGallery(&g, -1);
  const std::vector<Match> m =
      Identify(g, Feat(Seen(kViews[0], 1)), FlankGroup::kLeft, MatcherConfig{}, 10, Giraffe(1));
  ASSERT_FALSE(m.empty());
  for (const Match& x : m) {
    EXPECT_NE(x.individual, Giraffe(1));
    EXPECT_FALSE(x.verified) << x.individual;
  }
}

TEST(MatcherTest, ScoreRisesWithInliersAndMargin) {
  const ScoreConfig s;
  EXPECT_NEAR(CalibratedScore(40, 0, s), 0.5, 1e-9);
  EXPECT_LT(CalibratedScore(21, 0.4, s), 0.1);
  EXPECT_GT(CalibratedScore(96, 0.8, s), 0.999);
  EXPECT_LT(CalibratedScore(30, -0.5, s), CalibratedScore(30, 0.5, s));
  EXPECT_LT(CalibratedScore(20, 0, s), CalibratedScore(40, 0, s));
}

}  // namespace
}  // namespace doac
