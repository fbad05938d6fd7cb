#include "media/video_source.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

fs::path Dir(const std::string& name) {
  const fs::path dir = fs::path(DOAC_BINARY_DIR) / "video_source_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Frame i (from 1) shows its number as the brightness of a square, so a
// test can tell which frame it got even through lossy encoding.
cv::Mat NumberedFrame(int i) {
  cv::Mat m(96, 128, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(m, cv::Rect(32, 16, 64, 64), cv::Scalar::all(i * 6), cv::FILLED);
  return m;
}

int FrameNumber(const cv::Mat& m) {
  return static_cast<int>(std::lround(m.at<cv::Vec3b>(48, 64)[1] / 6.0));
}

std::string WriteVideo(const fs::path& dir, int frames, double fps) {
  const std::string path = (dir / "clip.avi").string();
  cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(128, 96));
  EXPECT_TRUE(w.isOpened());
  for (int i = 1; i <= frames; ++i) w.write(NumberedFrame(i));
  w.release();
  return path;
}

TEST(VideoSource, ReadsVideoFileInOrder) {
  const std::string path = WriteVideo(Dir("file"), 20, 25);
  auto src = OpenVideoSource(path);
  EXPECT_EQ(src->width(), 128);
  EXPECT_EQ(src->height(), 96);
  EXPECT_DOUBLE_EQ(src->fps(), 25);
  EXPECT_EQ(src->frame_count(), 20);
  EXPECT_FALSE(src->live());
  VideoFrame f;
  int n = 0;
  while (src->Read(&f)) {
    ++n;
    EXPECT_EQ(f.index, n);
    EXPECT_DOUBLE_EQ(f.t, (n - 1) / 25.0);
    EXPECT_EQ(FrameNumber(f.bgr), n);
  }
  EXPECT_EQ(n, 20);
}

TEST(VideoSource, ReadAtSeeksBothWays) {
  const std::string path = WriteVideo(Dir("seek"), 20, 25);
  auto src = OpenVideoSource(path);
  VideoFrame f;
  ASSERT_TRUE(src->ReadAt(15, &f));
  EXPECT_EQ(f.index, 15);
  EXPECT_EQ(FrameNumber(f.bgr), 15);
  ASSERT_TRUE(src->ReadAt(3, &f));
  EXPECT_EQ(FrameNumber(f.bgr), 3);
  ASSERT_TRUE(src->Read(&f));  // continues after the seek
  EXPECT_EQ(f.index, 4);
  EXPECT_EQ(FrameNumber(f.bgr), 4);
  EXPECT_FALSE(src->ReadAt(21, &f));
  EXPECT_FALSE(src->ReadAt(0, &f));
}

TEST(VideoSource, ImageFolderInNameOrder) {
  const fs::path dir = Dir("folder");
  for (int i : {3, 1, 2}) {
    cv::imwrite((dir / ("img_" + std::to_string(i) + ".png")).string(), NumberedFrame(i));
  }
  WriteFileAtomic((dir / "notes.txt").string(), "ignored");
  VideoSourceOptions o;
  o.image_fps = 2;
  auto src = OpenVideoSource(dir.string(), o);
  EXPECT_EQ(src->frame_count(), 3);
  VideoFrame f;
  for (int i = 1; i <= 3; ++i) {
    ASSERT_TRUE(src->Read(&f));
    EXPECT_EQ(FrameNumber(f.bgr), i);
    EXPECT_DOUBLE_EQ(f.t, (i - 1) / 2.0);
  }
  EXPECT_FALSE(src->Read(&f));
  ASSERT_TRUE(src->ReadAt(2, &f));
  EXPECT_EQ(FrameNumber(f.bgr), 2);
}

TEST(VideoSource, SingleImage) {
  const fs::path dir = Dir("image");
  cv::imwrite((dir / "one.jpg").string(), NumberedFrame(7));
  auto src = OpenVideoSource((dir / "one.jpg").string());
  VideoFrame f;
  ASSERT_TRUE(src->Read(&f));
  EXPECT_EQ(f.index, 1);
  EXPECT_FALSE(src->Read(&f));
}

TEST(VideoSource, BadInputIsAnErrorNamingIt) {
  const fs::path dir = Dir("bad");
  const std::string garbage = (dir / "corrupt.mp4").string();
  WriteFileAtomic(garbage, std::string(4096, 'x'));
  try {
    OpenVideoSource(garbage);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.mp4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(OpenVideoSource((dir / "missing.mp4").string()), Error);
  WriteFileAtomic((dir / "bad.jpg").string(), "not an image");
  EXPECT_THROW(OpenVideoSource((dir / "bad.jpg").string()), Error);
  fs::create_directories(dir / "empty");
  EXPECT_THROW(OpenVideoSource((dir / "empty").string()), Error);
}

TEST(VideoSource, TruncatedVideoEndsWithoutCrash) {
  const fs::path dir = Dir("trunc");
  const std::string path = WriteVideo(dir, 30, 25);
  std::string bytes = ReadFile(path);
  const std::string cut = (dir / "cut.avi").string();
  WriteFileAtomic(cut, bytes.substr(0, bytes.size() / 2));
  // The first half of the frames are intact: they are read, in order, and
  // the cut ends the video instead of crashing or looping.
  auto src = OpenVideoSource(cut);
  VideoFrame f;
  int n = 0;
  while (n < 100 && src->Read(&f)) {
    ++n;
    EXPECT_EQ(FrameNumber(f.bgr), n);
  }
  EXPECT_GE(n, 5);
  EXPECT_LT(n, 30);
}

TEST(VideoSource, LatestOnlyDropsFramesASlowReaderMisses) {
  const std::string path = WriteVideo(Dir("latest"), 40, 100);
  VideoSourceOptions o;
  o.realtime = true;  // 100 fps: a frame every 10 ms
  o.latest_only = true;
  auto src = OpenVideoSource(path, o);
  EXPECT_TRUE(src->live());
  VideoFrame f;
  int64_t last = 0;
  int reads = 0;
  while (src->Read(&f)) {
    EXPECT_GT(f.index, last);
    EXPECT_EQ(FrameNumber(f.bgr), f.index);
    last = f.index;
    ++reads;
    std::this_thread::sleep_for(std::chrono::milliseconds(35));  // a slow model
  }
  EXPECT_EQ(last, 40);  // the newest frame always arrives
  EXPECT_LT(reads, 30);
  EXPECT_GT(src->dropped(), 10);
  EXPECT_EQ(reads + src->dropped(), 40);
}

}  // namespace
}  // namespace doac
