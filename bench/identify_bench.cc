// `doac identify` speed: one query crop against a gallery of 50 individuals
// (two photos each), the on-board budget of issue 23 being 150 ms on the
// 2-core development machine. The photos are real (identify/test_photos.h):
// the query is a giraffe of mixed_herd6.jpg seen rotated and scaled; the
// gallery holds that giraffe, the two others, and 47 patches of savanna
// from both aerial frames, each patch also seen a little rotated.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <string>

#include "identify/matcher.h"
#include "identify/test_photos.h"

namespace doac {
namespace {

struct Setup {
  Gallery gallery{GalleryConfig{}};
  cv::Mat query;
  Setup() {
    const cv::Mat& herd = test::HerdPhoto();
    const cv::Mat plains = cv::imread(test::AerialPath("plains_gazelle.jpg"));
    if (herd.empty() || plains.empty()) return;
    const FeatureConfig fc;
    int n = 0;
    auto add = [&](const std::string& ind, const cv::Mat& photo, const cv::Rect& box) {
      gallery.Add({ind, ind + "/a", FlankGroup::kLeft, ExtractRootSift(photo, box, fc, ind)});
      gallery.Add({ind, ind + "/b", FlankGroup::kLeft,
                   ExtractRootSift(test::Viewed(photo, box, 5, 1.1), {}, fc, ind)});
      ++n;
    };
    for (size_t i = 0; i < test::GiraffeBoxes().size(); ++i) {
      add("giraffe-" + std::to_string(i), herd, test::GiraffeBoxes()[i]);
    }
    for (int y = 1300; y < 2100 && n < 50; y += 300) {
      for (int x = 200; x < 3600 && n < 50; x += 340) {
        add("plains-" + std::to_string(n), plains, cv::Rect(x, y, 300, 260));
      }
    }
    for (int y = 2300; y < 2900 && n < 50; y += 400) {
      for (int x = 300; x + 300 < herd.cols && n < 50; x += 500) {
        const cv::Rect box(x, y, 300, 260);
        bool on_giraffe = false;
        for (const cv::Rect& g : test::GiraffeBoxes()) on_giraffe |= (box & g).area() > 0;
        if (!on_giraffe) add("herd-" + std::to_string(n), herd, box);
      }
    }
    gallery.Build();
    query = test::Viewed(herd, test::GiraffeBoxes()[0], 10, 0.8);
  }
};

Setup& Shared() {
  static Setup s;
  return s;
}

// Features of the query crop, then LNBNN, verification and scores.
void BM_IdentifyOneCrop(benchmark::State& state) {
  Setup& s = Shared();
  if (s.query.empty()) {
    state.SkipWithError("no ../shared/data/aerial photos");
    return;
  }
  const MatcherConfig cfg;
  for (auto _ : state) {
    const Features f = ExtractRootSift(s.query, {}, FeatureConfig{}, "query");
    const std::vector<Match> m = Identify(s.gallery, f, FlankGroup::kLeft, cfg, 5);
    if (m.empty() || m[0].individual != "giraffe-0" || !m[0].verified) {
      state.SkipWithError("the query was not identified");
      return;
    }
    benchmark::DoNotOptimize(m.data());
  }
  state.counters["gallery_individuals"] = s.gallery.individuals();
  state.counters["gallery_descriptors"] = s.gallery.descriptors(FlankGroup::kLeft);
}
BENCHMARK(BM_IdentifyOneCrop)->Unit(benchmark::kMillisecond);

// The two parts alone.
void BM_RootSiftOneCrop(benchmark::State& state) {
  Setup& s = Shared();
  if (s.query.empty()) {
    state.SkipWithError("no ../shared/data/aerial photos");
    return;
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(ExtractRootSift(s.query, {}, FeatureConfig{}, "query").keypoints);
  }
}
BENCHMARK(BM_RootSiftOneCrop)->Unit(benchmark::kMillisecond);

void BM_MatchOneCrop(benchmark::State& state) {
  Setup& s = Shared();
  if (s.query.empty()) {
    state.SkipWithError("no ../shared/data/aerial photos");
    return;
  }
  const Features f = ExtractRootSift(s.query, {}, FeatureConfig{}, "query");
  const MatcherConfig cfg;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Identify(s.gallery, f, FlankGroup::kLeft, cfg, 5).data());
  }
}
BENCHMARK(BM_MatchOneCrop)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doac

BENCHMARK_MAIN();
