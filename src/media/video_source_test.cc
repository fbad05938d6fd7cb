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

// A video whose container declares `frames` frames and whose bytes `from`
// to `to` (fractions of the media data) are zeroed: what a bad card sector
// does to a recording.
std::string WriteDamagedMp4(const fs::path& dir, int frames, double from, double to) {
  const std::string path = (dir / "clip.mp4").string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 25, cv::Size(128, 96));
    EXPECT_TRUE(w.isOpened());
    for (int i = 1; i <= frames; ++i) w.write(NumberedFrame(i));
  }
  std::string bytes = ReadFile(path);
  const size_t mdat = bytes.find("mdat");
  EXPECT_NE(mdat, std::string::npos);
  const size_t moov = bytes.find("moov");
  const size_t data_end = moov != std::string::npos && moov > mdat ? moov : bytes.size();
  const size_t len = data_end - mdat - 4;
  for (size_t k = mdat + 4 + static_cast<size_t>(from * len);
       k < mdat + 4 + static_cast<size_t>(to * len); ++k) {
    bytes[k] = 0;
  }
  const std::string damaged = (dir / "damaged.mp4").string();
  WriteFileAtomic(damaged, bytes);
  return damaged;
}

TEST(VideoSource, DamagedVideoIsDecodedPastTheDamageAndReported) {
  const fs::path dir = Dir("damaged");
  const std::string path = WriteDamagedMp4(dir, 30, 0.4, 0.5);
  std::vector<std::string> logged;
  VideoSourceOptions o;
  o.log = [&](const std::string& l) { logged.push_back(l); };
  auto src = OpenVideoSource(path, o);
  VideoFrame f;
  std::vector<int64_t> indices;
  cv::Mat last;
  while (src->Read(&f)) {
    indices.push_back(f.index);
    last = f.bgr.clone();
  }
  const DecodeStats s = src->decode_stats();
  EXPECT_EQ(s.expected, 30);
  EXPECT_EQ(s.decoded, static_cast<int64_t>(indices.size()));
  EXPECT_LT(s.decoded, 30);
  EXPECT_GE(s.damaged, 1);
  EXPECT_TRUE(s.at_end);
  // Decoding went on after the damage, and the frames after it kept their
  // true numbers.
  ASSERT_FALSE(indices.empty());
  EXPECT_EQ(indices.back(), 30);
  EXPECT_EQ(FrameNumber(last), 30);
  bool gap = false;
  for (size_t i = 1; i < indices.size(); ++i) {
    EXPECT_GT(indices[i], indices[i - 1]);
    gap = gap || indices[i] > indices[i - 1] + 1;
  }
  EXPECT_TRUE(gap);
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_EQ(logged[0], path + ": damaged video: decoded " + std::to_string(s.decoded) +
                           " of the 30 frames its container declares (" +
                           std::to_string(s.damaged) + " damaged stretch" +
                           (s.damaged == 1 ? "" : "es") + " skipped)");
  EXPECT_FALSE(src->Read(&f));
  EXPECT_EQ(logged.size(), 1u);
}

TEST(VideoSource, TruncatedVideoReportsFramesExpectedAgainstDecoded) {
  const fs::path dir = Dir("trunc_report");
  const std::string path = WriteVideo(dir, 30, 25);
  const std::string bytes = ReadFile(path);
  const std::string cut = (dir / "cut.avi").string();
  WriteFileAtomic(cut, bytes.substr(0, bytes.size() * 6 / 10));
  std::vector<std::string> logged;
  VideoSourceOptions o;
  o.log = [&](const std::string& l) { logged.push_back(l); };
  auto src = OpenVideoSource(cut, o);
  VideoFrame f;
  int n = 0;
  while (src->Read(&f)) ++n;
  EXPECT_GT(n, 5);
  EXPECT_LT(n, 30);
  EXPECT_EQ(src->decode_stats().expected, 30);
  EXPECT_EQ(src->decode_stats().decoded, n);
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_NE(logged[0].find("cut.avi: damaged video: decoded " + std::to_string(n) +
                           " of the 30 frames its container declares"),
            std::string::npos)
      << logged[0];
  // A whole video says nothing.
  logged.clear();
  auto whole = OpenVideoSource(path, o);
  while (whole->Read(&f)) {
  }
  EXPECT_EQ(whole->decode_stats().decoded, 30);
  EXPECT_TRUE(logged.empty());
}

TEST(VideoSource, DeviceIsNotCalledAMissingFile) {
  try {
    OpenVideoSource("/dev/zero");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "/dev/zero: is a character device, not a video file");
  }
  const fs::path dir = Dir("folder_as_image");
  try {
    OpenVideoSource((dir / "missing.mp4").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.mp4: no such video file"), std::string::npos);
  }
}

TEST(VideoSource, ImageFolderSkipsAnUnreadableImageAndSaysSo) {
  const fs::path dir = Dir("folder_damaged");
  for (int i = 1; i <= 4; ++i) {
    cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), NumberedFrame(i));
  }
  WriteFileAtomic((dir / "f3.png").string(), "not a png");
  std::vector<std::string> logged;
  VideoSourceOptions o;
  o.log = [&](const std::string& l) { logged.push_back(l); };
  auto src = OpenVideoSource(dir.string(), o);
  VideoFrame f;
  std::vector<int64_t> idx;
  while (src->Read(&f)) idx.push_back(f.index);
  EXPECT_EQ(idx, (std::vector<int64_t>{1, 2, 4}));
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_NE(logged[0].find("damaged folder: read 3 of its 4 images (first unreadable: "),
            std::string::npos)
      << logged[0];
  EXPECT_NE(logged[0].find("f3.png"), std::string::npos);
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
