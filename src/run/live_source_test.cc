// LiveSource with the perception pipeline, on scripted parts: a video that
// hands out a frame only when the test says so, and a perceiver whose
// detector waits for the test before it returns. Everything is ordered by
// condition variables (generous timeouts), nothing by sleeps.
#include "run/live_source.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>

#include "core/error.h"

namespace doac {
namespace {

constexpr auto kWait = std::chrono::seconds(20);

// What the test and the two doubles share.
struct Script {
  std::mutex mu;
  std::condition_variable cv;
  int frames_allowed = 0;     // the video returns frames 1..frames_allowed, then waits
  int reads = 0;              // Read calls that began (a call k+1 means frame k was handed over)
  bool end = false;           // the video ends once every allowed frame was read
  std::set<int64_t> release;  // frames whose Detect may return
  bool gate_poses = false;    // AddPoses waits for pose_release too
  std::set<int64_t> pose_release;
  std::vector<int64_t> detect_started, posed;
  int64_t throw_on = -1;  // Detect throws on this frame

  template <class Pred>
  void WaitFor(Pred p) {
    std::unique_lock<std::mutex> l(mu);
    ASSERT_TRUE(cv.wait_for(l, kWait, p)) << "timed out";
  }
  void Allow(int n) {
    std::lock_guard<std::mutex> l(mu);
    frames_allowed = n;
    cv.notify_all();
  }
  void Release(int64_t f) {
    std::lock_guard<std::mutex> l(mu);
    release.insert(f);
    cv.notify_all();
  }
  // The video ends and every gate opens (before the source is destroyed:
  // it joins its threads).
  void End() {
    std::lock_guard<std::mutex> l(mu);
    end = true;
    cv.notify_all();
  }
  void ReleasePose(int64_t f) {
    std::lock_guard<std::mutex> l(mu);
    pose_release.insert(f);
    cv.notify_all();
  }
};

class ScriptedVideo : public VideoSource {
 public:
  explicit ScriptedVideo(Script* s) : s_(s) {}
  bool Read(VideoFrame* f) override {
    std::unique_lock<std::mutex> l(s_->mu);
    const int k = ++s_->reads;
    s_->cv.notify_all();
    s_->cv.wait(l, [&] { return s_->frames_allowed >= k || s_->end; });
    if (s_->frames_allowed < k) return false;
    f->index = k;
    f->t = (k - 1) / 30.0;
    // The frame index in the top-left pixel: the perceiver reads it back.
    f->bgr = cv::Mat(4, 4, CV_8UC3, cv::Scalar(static_cast<double>(k), 0, 0));
    return true;
  }
  bool ReadAt(int64_t, VideoFrame*) override { return false; }
  double fps() const override { return 30; }
  int width() const override { return 4; }
  int height() const override { return 4; }
  int64_t frame_count() const override { return -1; }
  int64_t dropped() const override { return 0; }
  bool live() const override { return true; }
  const std::string& name() const override { return name_; }

 private:
  Script* s_;
  std::string name_ = "scripted";
};

// Detect waits until the test releases the frame; AddPoses records the
// frame it posed (the pose stage ran on it).
class GatedPerceiver : public Perceiver {
 public:
  explicit GatedPerceiver(Script* s) : s_(s) {}
  std::vector<Detection> Process(const cv::Mat& bgr) override {
    std::vector<Detection> d = Detect(bgr);
    AddPoses(bgr, &d);
    return d;
  }
  std::vector<Detection> Detect(const cv::Mat& bgr, StageTimes* = nullptr) override {
    const int64_t k = bgr.at<cv::Vec3b>(0, 0)[0];
    std::unique_lock<std::mutex> l(s_->mu);
    s_->detect_started.push_back(k);
    s_->cv.notify_all();
    s_->cv.wait(l, [&] { return s_->release.count(k) > 0 || s_->end; });
    if (k == s_->throw_on) throw Error("detector.torchscript: forward failed (injected)");
    Detection d;
    d.box = {1, 1, 3, 3};
    d.conf = 0.9f;
    d.cls = static_cast<int>(k);
    return {d};
  }
  void AddPoses(const cv::Mat& bgr, std::vector<Detection>*, StageTimes* = nullptr) override {
    const int64_t k = bgr.at<cv::Vec3b>(0, 0)[0];
    std::unique_lock<std::mutex> l(s_->mu);
    s_->cv.wait(l, [&] { return !s_->gate_poses || s_->pose_release.count(k) > 0 || s_->end; });
    s_->posed.push_back(k);
    s_->cv.notify_all();
  }
  const std::vector<std::string>& DetClasses() const override { return names_; }
  bool HasPose() const override { return true; }

 private:
  Script* s_;
  std::vector<std::string> names_{"zebra"};
};

// The script and the source under test; the video ends before the source
// is destroyed.
struct Rig {
  explicit Rig(bool pipelined) {
    LiveSourceConfig c;
    c.control_hz = 200;
    c.pipelined = pipelined;
    c.cores = 2;
    src = std::make_unique<LiveSource>(std::make_unique<ScriptedVideo>(&s),
                                       std::make_unique<GatedPerceiver>(&s), nullptr, c);
  }
  ~Rig() {
    s.End();
    src.reset();
  }
  Script s;
  std::unique_ptr<LiveSource> src;
};

// Ticks until an observation comes (or the source ends: nullopt).
std::optional<Observation> NextObservation(LiveSource* src) {
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  std::optional<Observation> obs;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!src->Next(&obs)) return std::nullopt;
    if (obs) return obs;
  }
  ADD_FAILURE() << "no observation in time";
  return std::nullopt;
}

// Frames arriving while the detector is busy replace each other in the
// newest-frame slot (counted as dropped); the detector starts the newest
// one the moment it is free, while the pose stage works on the frame before.
TEST(LiveSourcePipeline, NewestFrameWhenTheDetectorIsFreeDropsCountedOrderKept) {
  Rig rig(true);
  Script& s = rig.s;
  LiveSource* src = rig.src.get();
  EXPECT_STREQ(src->perception_mode(), "split");
  s.Allow(1);
  s.WaitFor([&] { return s.detect_started.size() == 1; });  // frame 1 in the detector
  s.Allow(4);
  s.WaitFor([&] { return s.reads == 5; });  // frames 2, 3, 4 arrived; 2 and 3 replaced
  EXPECT_EQ(src->frames_dropped(), 2);
  s.Release(1);
  // Frame 1 goes to the pose stage and the detector takes frame 4 at once.
  s.WaitFor([&] { return s.detect_started.size() == 2 && s.detect_started[1] == 4; });
  s.WaitFor([&] { return s.posed.size() == 1; });
  std::optional<Observation> o = NextObservation(src);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->frame.frame_idx, 1);
  ASSERT_EQ(o->frame.detections.size(), 1u);
  EXPECT_EQ(o->frame.detections[0].cls, 1);
  EXPECT_EQ(o->dropped_before, 0);
  s.Release(4);
  o = NextObservation(src);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->frame.frame_idx, 4);
  EXPECT_EQ(o->dropped_before, 2);
  EXPECT_FALSE(src->ImageOf(4).empty());
  EXPECT_EQ(src->frames_in(), 4);
  // The end of the video ends the source once the last frame is out.
  s.End();
  std::optional<Observation> none;
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  bool ended = false;
  while (!ended && std::chrono::steady_clock::now() < deadline) ended = !src->Next(&none);
  EXPECT_TRUE(ended);
  EXPECT_EQ(src->error(), "");
}

// Pipelined: the detector starts frame 2 while the pose stage still works on
// frame 1; the results come out in frame order.
TEST(LiveSourcePipeline, DetectorOfTheNextFrameBesideThePoseOfThisOne) {
  Rig rig(true);
  Script& s = rig.s;
  LiveSource* src = rig.src.get();
  {
    std::lock_guard<std::mutex> l(s.mu);
    s.gate_poses = true;
  }
  s.Release(1);
  s.Release(2);
  s.Allow(1);
  s.WaitFor([&] { return s.detect_started.size() == 1; });
  s.Allow(2);
  s.WaitFor([&] { return s.detect_started.size() == 2; });
  {
    std::lock_guard<std::mutex> l(s.mu);
    EXPECT_TRUE(s.posed.empty());  // frame 1 is still in the pose stage
  }
  for (int64_t want : {1, 2}) {
    s.ReleasePose(want);  // one at a time: a tick takes each result
    std::optional<Observation> o = NextObservation(src);
    ASSERT_TRUE(o);
    EXPECT_EQ(o->frame.frame_idx, want);
  }
  EXPECT_EQ(src->frames_dropped(), 0);
}

// Serial: one frame at a time; frames arriving meanwhile are dropped.
TEST(LiveSourcePipeline, SerialHoldsOneFrameAtATime) {
  Rig rig(false);
  Script& s = rig.s;
  LiveSource* src = rig.src.get();
  EXPECT_STREQ(src->perception_mode(), "serial");
  s.Allow(1);
  s.WaitFor([&] { return s.detect_started.size() == 1; });
  s.Allow(3);
  s.WaitFor([&] { return s.reads == 4; });
  s.Release(1);
  s.WaitFor([&] { return s.posed.size() == 1; });
  std::optional<Observation> o = NextObservation(src);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->frame.frame_idx, 1);
  s.WaitFor([&] { return s.detect_started.size() == 2 && s.detect_started[1] == 3; });
  EXPECT_EQ(src->frames_dropped(), 1);
  s.Release(3);
  o = NextObservation(src);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->frame.frame_idx, 3);
}

// A detector that throws ends the source with the model's message; the
// frames before it were delivered.
TEST(LiveSourcePipeline, PerceptionErrorEndsTheSourceWithItsMessage) {
  Rig rig(true);
  Script& s = rig.s;
  LiveSource* src = rig.src.get();
  s.throw_on = 2;
  s.Release(1);
  s.Release(2);
  s.Allow(1);
  std::optional<Observation> o = NextObservation(src);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->frame.frame_idx, 1);
  s.Allow(2);
  EXPECT_FALSE(NextObservation(src));
  EXPECT_NE(src->error().find("detector.torchscript: forward failed"), std::string::npos);
}

}  // namespace
}  // namespace doac
