#include "identify/matcher.h"

#include <gtest/gtest.h>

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

// Every giraffe but `skip` (-1: none) and the ground patches, all "left".
void FillGallery(Gallery* g, int skip) {
  for (int i = 0; i < static_cast<int>(GiraffeBoxes().size()); ++i) {
    if (i == skip) continue;
    g->Add({Giraffe(i), Giraffe(i), FlankGroup::kLeft, Feat(HerdPhoto()(GiraffeBoxes()[i]))});
  }
  for (size_t i = 0; i < GroundBoxes().size(); ++i) {
    const std::string n = "ground-" + std::to_string(i);
    g->Add({n, n, FlankGroup::kLeft, Feat(HerdPhoto()(GroundBoxes()[i]))});
  }
  g->Build();
}

struct Case {
  const char* name;
  double deg, scale, blur;
  int jpeg;
};
const Case kCases[] = {{"identity", 0, 1, 0, 0},   {"rot+15", 15, 1, 0, 0}, {"rot-15", -15, 1, 0, 0},
                       {"rot+8", 8, 1, 0, 0},      {"scale0.7", 0, 0.7, 0, 0},
                       {"scale1.4", 0, 1.4, 0, 0}, {"blur1.5", 0, 1, 1.5, 0},
                       {"jpeg60", 0, 1, 0, 60},    {"all", 10, 0.8, 1.0, 60}};

cv::Mat Apply(const Case& c, int giraffe) {
  cv::Mat img = test::Viewed(HerdPhoto(), GiraffeBoxes()[giraffe], c.deg, c.scale);
  if (c.blur > 0) img = test::Blurred(img, c.blur);
  if (c.jpeg > 0) img = test::Jpeg(img, c.jpeg);
  return img;
}

TEST(MatcherTest, Measure) {
  DOAC_NEED_HERD_PHOTO();
  Gallery g(GalleryConfig{});
  FillGallery(&g, -1);
  for (int i = 0; i < 3; ++i) {
    for (const Case& c : kCases) {
      const std::vector<Match> m = Identify(g, Feat(Apply(c, i)), FlankGroup::kLeft, MatcherConfig{}, 3);
      std::printf("giraffe %d %-9s:", i, c.name);
      for (const Match& x : m) std::printf("  %s lnbnn %.2f margin %.2f inl %d score %.3f |", x.individual.c_str(), x.lnbnn, x.margin, x.inliers, x.score);
      std::printf("\n");
    }
  }
  for (int i = 0; i < 3; ++i) {
    Gallery g2(GalleryConfig{});
    FillGallery(&g2, i);
    for (const Case& c : kCases) {
      const std::vector<Match> m = Identify(g2, Feat(Apply(c, i)), FlankGroup::kLeft, MatcherConfig{}, 3);
      std::printf("absent %d %-9s:", i, c.name);
      for (const Match& x : m) std::printf("  %s lnbnn %.2f margin %.2f inl %d score %.3f |", x.individual.c_str(), x.lnbnn, x.margin, x.inliers, x.score);
      std::printf("\n");
    }
  }
}

}  // namespace
}  // namespace doac
