#include "perception/pipeline.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

namespace doac {
namespace {

// Detects one box whose x0 is the frame's first pixel value; the pose stage
// writes that value into the pose too. Frame 13 throws in Detect. The two
// stages count how often they ran at the same time.
class FakePerceiver : public Perceiver {
 public:
  std::vector<Detection> Process(const cv::Mat& bgr) override {
    std::vector<Detection> d = Detect(bgr, nullptr);
    AddPoses(bgr, &d, nullptr);
    return d;
  }
  std::vector<Detection> Detect(const cv::Mat& bgr, StageTimes* t) override {
    Busy guard(this);
    const int v = bgr.at<uint8_t>(0, 0);
    if (v == 1) {
      std::lock_guard<std::mutex> l(mu_);
      detect1_started_ = true;
      cv_.notify_all();
    }
    if (v == 13) throw std::runtime_error("frame 13 is bad");
    Detection d;
    d.box = Box{static_cast<float>(v), 0, static_cast<float>(v) + 10, 10};
    d.conf = 0.9f;
    if (t != nullptr) t->detector_ms = 1;
    Spin();
    return {d};
  }
  void AddPoses(const cv::Mat& bgr, std::vector<Detection>* dets, StageTimes* t) override {
    Busy guard(this);
    if (wait_in_pose0 && bgr.at<uint8_t>(0, 0) == 0) {
      // Frame 0's pose waits for frame 1's detector to start: it can only
      // start when the stages run on threads of their own.
      std::unique_lock<std::mutex> l(mu_);
      pose0_saw_detect1 =
          cv_.wait_for(l, std::chrono::seconds(20), [&] { return detect1_started_; });
    }
    PoseProbs p{};
    p[0] = bgr.at<uint8_t>(0, 0) / 255.f;
    for (auto& d : *dets) d.pose = p;
    if (t != nullptr) t->pose_ms = 2;
    Spin();
  }
  const std::vector<std::string>& DetClasses() const override { return names_; }
  bool HasPose() const override { return true; }

  std::atomic<int> overlaps{0};
  bool wait_in_pose0 = false;
  bool pose0_saw_detect1 = false;

 private:
  struct Busy {
    explicit Busy(FakePerceiver* p) : p_(p) {
      if (p_->busy_.fetch_add(1) > 0) ++p_->overlaps;
    }
    ~Busy() { p_->busy_.fetch_sub(1); }
    FakePerceiver* p_;
  };
  // A little work, so that stages have a chance to overlap (no sleeps).
  void Spin() {
    volatile double x = 0;
    for (int i = 0; i < 200000; ++i) x = x + i * 1e-9;
  }
  std::atomic<int> busy_{0};
  std::mutex mu_;
  std::condition_variable cv_;
  bool detect1_started_ = false;
  std::vector<std::string> names_{"animal"};
};

cv::Mat Frame(int v) { return cv::Mat(4, 4, CV_8UC1, cv::Scalar(v)); }

void RunInOrder(bool split) {
  FakePerceiver p;
  PipelineOptions o;
  o.split_stages = split;
  o.cores = 2;
  PerceptionPipeline<int> pipe(&p, o);
  EXPECT_EQ(pipe.threads_per_stage(), split ? 1 : 2);
  std::thread producer([&] {
    for (int i = 0; i < 40; ++i) ASSERT_TRUE(pipe.Push(i, Frame(i)));
    pipe.CloseInput();
  });
  PerceptionPipeline<int>::Item it;
  int next = 0;
  while (pipe.Pop(&it)) {
    EXPECT_EQ(it.meta, next);
    if (next == 13) {
      EXPECT_EQ(it.error, "frame 13 is bad");
      EXPECT_TRUE(it.dets.empty());
    } else {
      EXPECT_EQ(it.error, "");
      ASSERT_EQ(it.dets.size(), 1u);
      EXPECT_FLOAT_EQ(it.dets[0].box.x1, next);
      ASSERT_TRUE(it.dets[0].pose.has_value());
      EXPECT_FLOAT_EQ((*it.dets[0].pose)[0], next / 255.f);
      EXPECT_DOUBLE_EQ(it.times.detector_ms, 1);
      EXPECT_DOUBLE_EQ(it.times.pose_ms, 2);
    }
    EXPECT_GE(it.done_s, it.pushed_s);
    ++next;
  }
  producer.join();
  EXPECT_EQ(next, 40);
  EXPECT_EQ(pipe.in_flight(), 0u);
  if (!split) {
    EXPECT_EQ(p.overlaps.load(), 0) << "one worker never runs two stages at once";
  }
}

TEST(PerceptionPipeline, SplitStagesKeepOrderAndCarryErrors) { RunInOrder(true); }
TEST(PerceptionPipeline, SerialKeepsOrderAndCarriesErrors) { RunInOrder(false); }

TEST(PerceptionPipeline, SplitStagesRunDetectorBesidePose) {
  FakePerceiver p;
  p.wait_in_pose0 = true;
  PipelineOptions o;
  o.cores = 2;
  PerceptionPipeline<int> pipe(&p, o);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(pipe.Push(i, Frame(i)));
  pipe.CloseInput();
  PerceptionPipeline<int>::Item it;
  int n = 0;
  while (pipe.Pop(&it)) ++n;
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(p.pose0_saw_detect1) << "frame 1's detector did not run beside frame 0's pose";
}

TEST(PerceptionPipeline, PopTimesOutWhenNothingIsReady) {
  FakePerceiver p;
  PerceptionPipeline<int> pipe(&p, PipelineOptions{});
  PerceptionPipeline<int>::Item it;
  bool timed_out = false;
  EXPECT_FALSE(pipe.Pop(&it, 0.0, &timed_out));
  EXPECT_TRUE(timed_out);
  pipe.CloseInput();
  EXPECT_FALSE(pipe.Pop(&it, -1, &timed_out));
  EXPECT_FALSE(timed_out);
}

TEST(PerceptionPipeline, FeederFeedsInOrderAndKeepsItsError) {
  FakePerceiver p;
  PerceptionPipeline<int> pipe(&p, PipelineOptions{});
  int n = 0;
  pipe.StartFeeder([&](int* meta, cv::Mat* bgr) {
    if (n == 5) throw std::runtime_error("decode failed at 5");
    *meta = n;
    *bgr = Frame(n);
    ++n;
    return true;
  });
  PerceptionPipeline<int>::Item it;
  int next = 0;
  while (pipe.Pop(&it)) EXPECT_EQ(it.meta, next++);
  EXPECT_EQ(next, 5);
  ASSERT_TRUE(pipe.feeder_error());
  EXPECT_THROW(std::rethrow_exception(pipe.feeder_error()), std::runtime_error);
}

TEST(PerceptionPipeline, TornDownWhileFullDoesNotHang) {
  FakePerceiver p;
  auto pipe = std::make_unique<PerceptionPipeline<int>>(&p, PipelineOptions{});
  int n = 0;
  pipe->StartFeeder([&](int* meta, cv::Mat* bgr) {
    *meta = n;
    *bgr = Frame(n++ % 200);
    return true;  // an endless source: only the destructor stops it
  });
  PerceptionPipeline<int>::Item it;
  ASSERT_TRUE(pipe->Pop(&it));
  pipe.reset();  // must return (threads blocked on full queues are released)
  SUCCEED();
}

TEST(PerceptionPipeline, PushAfterCloseIsRefused) {
  FakePerceiver p;
  PerceptionPipeline<int> pipe(&p, PipelineOptions{});
  pipe.CloseInput();
  EXPECT_FALSE(pipe.Push(1, Frame(1)));
}

}  // namespace
}  // namespace doac
