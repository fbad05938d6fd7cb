#include "media/prefetch_source.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>
#include <vector>

#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

// A seekable source of `frames` 4x4 frames whose pixels hold their index;
// it notes which thread read each frame and can throw at one frame.
class CountingSource : public VideoSource {
 public:
  CountingSource(int frames, int throw_at = 0) : frames_(frames), throw_at_(throw_at) {}

  bool Read(VideoFrame* f) override {
    if (pos_ >= frames_) return false;
    if (pos_ + 1 == throw_at_) throw Error("clip.mp4: corrupt packet at frame 5");
    ++pos_;
    f->bgr = cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(pos_));
    f->index = pos_;
    f->t = (pos_ - 1) / 25.0;
    {
      std::lock_guard<std::mutex> lock(mu);
      reader_threads.push_back(std::this_thread::get_id());
      ++reads;
    }
    cv.notify_all();
    return true;
  }
  bool ReadAt(int64_t index, VideoFrame* f) override {
    if (index < 1 || index > frames_) return false;
    pos_ = index - 1;
    return Read(f);
  }
  double fps() const override { return 25; }
  int width() const override { return 4; }
  int height() const override { return 4; }
  int64_t frame_count() const override { return frames_; }
  int64_t dropped() const override { return 0; }
  bool live() const override { return false; }
  const std::string& name() const override { return name_; }

  std::mutex mu;
  std::condition_variable cv;
  std::vector<std::thread::id> reader_threads;
  int reads = 0;

 private:
  int frames_;
  int throw_at_;
  int64_t pos_ = 0;
  std::string name_ = "clip.mp4";
};

int Pixel(const VideoFrame& f) { return f.bgr.at<cv::Vec3b>(0, 0)[0]; }

TEST(PrefetchSource, EveryNKeepsRealIndexesAndTimestamps) {
  PrefetchSource src(std::make_unique<CountingSource>(10), {/*every_n=*/3, /*depth=*/2});
  std::vector<int64_t> got;
  VideoFrame f;
  while (src.Read(&f)) {
    got.push_back(f.index);
    EXPECT_DOUBLE_EQ(f.t, (f.index - 1) / 25.0);
    EXPECT_EQ(Pixel(f), f.index);
  }
  EXPECT_EQ(got, (std::vector<int64_t>{1, 4, 7, 10}));
  EXPECT_EQ(src.decoded(), 10);
  EXPECT_FALSE(src.Read(&f));  // stays at the end
}

TEST(PrefetchSource, DecodesAheadOnItsOwnThread) {
  auto inner = std::make_unique<CountingSource>(50);
  CountingSource* raw = inner.get();
  PrefetchSource src(std::move(inner), {/*every_n=*/1, /*depth=*/4});
  {
    // Four frames are decoded before anyone asks for one.
    std::unique_lock<std::mutex> lock(raw->mu);
    ASSERT_TRUE(raw->cv.wait_for(lock, std::chrono::seconds(10), [&] { return raw->reads >= 4; }));
    for (const auto& id : raw->reader_threads) EXPECT_NE(id, std::this_thread::get_id());
  }
  VideoFrame f;
  for (int i = 1; i <= 50; ++i) {
    ASSERT_TRUE(src.Read(&f));
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(Pixel(f), i);  // frames queued together do not share pixels
  }
  EXPECT_FALSE(src.Read(&f));
}

TEST(PrefetchSource, SourceErrorComesAfterTheFramesBeforeIt) {
  PrefetchSource src(std::make_unique<CountingSource>(10, /*throw_at=*/5), {});
  VideoFrame f;
  for (int i = 1; i <= 4; ++i) {
    ASSERT_TRUE(src.Read(&f));
    EXPECT_EQ(f.index, i);
  }
  try {
    src.Read(&f);
    FAIL() << "expected the source's error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "clip.mp4: corrupt packet at frame 5");
  }
  EXPECT_FALSE(src.Read(&f));
}

TEST(PrefetchSource, ReadAtLeavesTheDecoderWhereItWas) {
  PrefetchSource src(std::make_unique<CountingSource>(30), {/*every_n=*/2, /*depth=*/3});
  VideoFrame f;
  ASSERT_TRUE(src.Read(&f));
  EXPECT_EQ(f.index, 1);
  VideoFrame old;
  ASSERT_TRUE(src.ReadAt(20, &old));
  EXPECT_EQ(old.index, 20);
  EXPECT_EQ(Pixel(old), 20);
  EXPECT_FALSE(src.ReadAt(31, &old));
  std::vector<int64_t> got;
  while (src.Read(&f)) got.push_back(f.index);
  std::vector<int64_t> want;
  for (int64_t i = 3; i <= 29; i += 2) want.push_back(i);
  EXPECT_EQ(got, want);  // nothing skipped or repeated
}

TEST(PrefetchSource, RejectsBadOptions) {
  EXPECT_THROW(PrefetchSource(std::make_unique<CountingSource>(3), {0, 4}), Error);
  EXPECT_THROW(PrefetchSource(std::make_unique<CountingSource>(3), {1, 0}), Error);
}

TEST(PrefetchSource, RealVideoFile) {
  const fs::path dir = fs::path(testing::TempDir()) / ("prefetch_real_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "clip.avi").string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 1; i <= 12; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(i * 15)));
  }
  PrefetchSource src(OpenVideoSource(path), {/*every_n=*/4, /*depth=*/2});
  EXPECT_EQ(src.frame_count(), 12);
  EXPECT_DOUBLE_EQ(src.fps(), 10);
  VideoFrame f;
  std::vector<int64_t> got;
  while (src.Read(&f)) {
    got.push_back(f.index);
    EXPECT_NEAR(f.t, (f.index - 1) / 10.0, 1e-9);
    EXPECT_NEAR(f.bgr.at<cv::Vec3b>(24, 32)[1], f.index * 15, 3);
  }
  EXPECT_EQ(got, (std::vector<int64_t>{1, 5, 9}));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace doac
