// The appearance check through the mission loop: a capture's crop becomes
// a reference, a controller's question goes to the matcher with its pixels,
// and the verdict comes back to the controller ticks later, when due.
#include <gtest/gtest.h>

#include "identify/test_photos.h"
#include "run/mission_loop.h"

namespace doac {
namespace {

Box AsBox(const cv::Rect& r) {
  return Box{static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.x + r.width),
             static_cast<float>(r.y + r.height)};
}

// Frames 1..n at 10 Hz, each the herd photo (real giraffes) as its image.
class PhotoSource : public FrameSource {
 public:
  explicit PhotoSource(int n) : n_(n) {}
  bool Next(std::optional<Observation>* obs) override {
    obs->reset();
    if (k_ >= n_) return false;
    ++k_;
    now_ = 0.1 * k_;
    Observation o;
    o.frame.frame_idx = k_;
    o.frame.t = now_;
    o.frame.width = test::HerdPhoto().cols;
    o.frame.height = test::HerdPhoto().rows;
    o.image = test::HerdPhoto();
    o.available_s = o.perceived_s = now_;
    *obs = o;
    return true;
  }
  double Now() override { return now_; }
  cv::Mat ImageOf(int64_t) override { return cv::Mat(); }
  std::vector<std::string> ClassNames() const override { return {"giraffe"}; }

 private:
  int n_, k_ = 0;
  double now_ = 0;
};

// Frame 1: captures giraffe 0's left flank as individual 1. Frame 2: asks
// whether individual 2, seen in the same box, is individual 1.
class Asking : public Controller {
 public:
  ControlOutput Step(const FrameInput& f) override {
    frame_ = f.frame_idx;
    ControlOutput out;
    const Box b = AsBox(test::GiraffeBoxes()[0]);
    if (f.frame_idx == 1) {
      CaptureDecision c;
      c.reason = "abs_500x500";
      c.box = b;
      c.pose = Pose::kLeft;
      c.individual = 1;
      out.capture = c;
    }
    if (f.frame_idx == 2) {
      AppearanceQuery q;
      q.individual = 2;
      q.flank = Pose::kLeft;
      q.frame_idx = f.frame_idx;
      q.box = b;
      q.candidates = {1};
      out.appearance.push_back(q);
    }
    return out;
  }
  void OnAppearance(const AppearanceVerdict& v) override {
    verdicts->push_back(v);
    verdict_before_frame->push_back(frame_ + 1);
  }
  bool Done() const override { return false; }
  std::string Name() const override { return "asking"; }
  std::vector<AppearanceVerdict>* verdicts = nullptr;
  std::vector<int64_t>* verdict_before_frame = nullptr;

 private:
  int64_t frame_ = 0;
};

TEST(MissionLoopAppearance, AVerdictArrivesWhenDueAndNamesTheCapturedIndividual) {
  ASSERT_FALSE(test::HerdPhoto().empty()) << "shared/data/aerial/mixed_herd6.jpg is missing";
  std::vector<AppearanceVerdict> verdicts;
  std::vector<int64_t> at;
  AppearanceServiceConfig ac;
  ac.sim_latency_s = 0.5;  // asked at 0.2 s: due at 0.7 s, before frame 7's step
  AppearanceService service(ac);
  PhotoSource src(12);
  MissionLoopOptions o;
  o.make_controller = [&] {
    auto c = std::make_unique<Asking>();
    c->verdicts = &verdicts;
    c->verdict_before_frame = &at;
    return c;
  };
  o.log = [](const std::string&) {};
  o.appearance = &service;
  const MissionResult r = RunMission(&src, o);
  ASSERT_EQ(verdicts.size(), 1u);
  EXPECT_EQ(verdicts[0].individual, 2);
  EXPECT_EQ(verdicts[0].same_as, 1);
  EXPECT_GE(verdicts[0].inliers, 40);
  EXPECT_EQ(at[0], 7);
  EXPECT_EQ(r.appearance_verdicts, 1);
  EXPECT_EQ(r.appearance_skipped, 0);
  EXPECT_EQ(service.stats().references, 1);
}

}  // namespace
}  // namespace doac
