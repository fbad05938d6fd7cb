#include "media/video_source.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <thread>
#include <vector>

#include "core/error.h"

namespace doac {
namespace {

using Clock = std::chrono::steady_clock;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Sleeps until `t` seconds after `start` (realtime pacing).
void PaceTo(Clock::time_point start, double t) {
  std::this_thread::sleep_until(
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t)));
}

void LogLine(const VideoSourceOptions& opts, const std::string& line) {
  if (opts.log) {
    opts.log(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

// Refuses what is not a regular file, naming what it is.
void RequireRegularFile(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_regular_file(st)) return;
  if (!fs::exists(st)) throw Error(path + ": no such " + what);
  if (fs::is_directory(st)) throw Error(path + ": is a folder, not a " + what);
  const char* kind = fs::is_character_file(st) ? "a character device"
                     : fs::is_block_file(st)   ? "a block device"
                     : fs::is_fifo(st)         ? "a pipe"
                     : fs::is_socket(st)       ? "a socket"
                                               : "not a regular file";
  throw Error(path + ": is " + std::string(kind) + ", not a " + what);
}

// A video file through OpenCV's FFmpeg backend.
class FileSource : public VideoSource {
 public:
  FileSource(const std::string& path, const VideoSourceOptions& opts)
      : name_(path), realtime_(opts.realtime), opts_(opts) {
    RequireRegularFile(path, "video file");
    if (!cap_.open(path, cv::CAP_FFMPEG) || !cap_.isOpened()) {
      throw Error(path + ": cannot open video (unknown format or corrupt file)");
    }
    if (!cap_.read(first_) || first_.empty()) {
      throw Error(path + ": video has no decodable frame (corrupt or empty file)");
    }
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0 && fps_ < 1000)) fps_ = 30;
    width_ = first_.cols;
    height_ = first_.rows;
    count_ = static_cast<int64_t>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
    if (count_ <= 0) count_ = -1;
    first_ms_ = cap_.get(cv::CAP_PROP_POS_MSEC);
    have_first_ = true;
  }

  bool Read(VideoFrame* f) override {
    if (start_ == Clock::time_point()) start_ = Clock::now();
    if (at_end_) return false;
    bool skipped_damage = false;
    if (!DecodeNext(f, &skipped_damage)) {
      at_end_ = true;
      if (count_ > 0 && decoded_ < count_) {
        LogLine(opts_, name_ + ": damaged video: decoded " + std::to_string(decoded_) + " of the " +
                           std::to_string(count_) + " frames its container declares (" +
                           std::to_string(damaged_) + " damaged stretch" +
                           (damaged_ == 1 ? "" : "es") + " skipped)");
      }
      return false;
    }
    ++decoded_;
    if (skipped_damage) ++damaged_;
    if (realtime_) PaceTo(start_, f->t);
    return true;
  }

  DecodeStats decode_stats() const override {
    DecodeStats s;
    s.expected = count_;
    s.decoded = decoded_;
    s.damaged = damaged_;
    s.at_end = at_end_;
    return s;
  }

  bool ReadAt(int64_t index, VideoFrame* f) override {
    if (index < 1 || (count_ > 0 && index > count_)) return false;
    if (index <= pos_ || index > pos_ + 64) {
      // Seek (OpenCV decodes from the previous key frame, so the frame is exact).
      have_first_ = false;
      first_ = cv::Mat();
      if (!cap_.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(index - 1))) return false;
      pos_ = index - 1;
    }
    while (pos_ < index - 1) {
      if (have_first_) {
        have_first_ = false;
        first_ = cv::Mat();
      } else if (!cap_.grab()) {
        return false;
      }
      ++pos_;
    }
    bool skipped_damage = false;
    return DecodeNext(f, &skipped_damage) && f->index == index;
  }

  double fps() const override { return fps_; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  int64_t frame_count() const override { return count_; }
  int64_t dropped() const override { return 0; }
  bool live() const override { return false; }
  const std::string& name() const override { return name_; }

 private:
  // The next frame, past damage when needed; false at the end.
  bool DecodeNext(VideoFrame* f, bool* skipped_damage) {
    if (have_first_) {
      f->bgr = first_;
      first_ = cv::Mat();
      have_first_ = false;
      f->index = ++pos_;
    } else if (cap_.read(f->bgr) && !f->bgr.empty()) {
      f->index = ++pos_;
    } else if (ReadPastDamage(f)) {
      *skipped_damage = true;
    } else {
      return false;
    }
    f->t = (f->index - 1) / fps_;
    return true;
  }

  // After a failed read short of the declared end: the decoder gives up on
  // damaged packets one read at a time, so read on (a bounded number of
  // times) until a frame comes; its index comes from its timestamp, so the
  // frames after the damage keep their place.
  bool ReadPastDamage(VideoFrame* f) {
    if (count_ <= 0 || pos_ >= count_) return false;
    const int64_t tries = std::min<int64_t>(count_ - pos_ + 8, 1024);
    for (int64_t k = 0; k < tries; ++k) {
      if (!cap_.read(f->bgr) || f->bgr.empty()) continue;
      int64_t idx = pos_ + 1;
      const double ms = cap_.get(cv::CAP_PROP_POS_MSEC);
      if (std::isfinite(ms) && ms > first_ms_) {
        idx = std::max<int64_t>(idx, std::llround((ms - first_ms_) * fps_ / 1000.0) + 1);
      }
      pos_ = idx;
      f->index = idx;
      return true;
    }
    return false;
  }

  std::string name_;
  cv::VideoCapture cap_;
  cv::Mat first_;
  bool have_first_ = false;
  bool realtime_ = false;
  VideoSourceOptions opts_;
  double first_ms_ = 0;
  int64_t decoded_ = 0, damaged_ = 0;
  bool at_end_ = false;
  double fps_ = 30;
  int width_ = 0, height_ = 0;
  int64_t count_ = -1;
  int64_t pos_ = 0;  // index of the last frame returned
  Clock::time_point start_{};
};

// One image or a folder of images, in name order.
class ImageSource : public VideoSource {
 public:
  ImageSource(const std::string& name, std::vector<std::string> files,
              const VideoSourceOptions& opts)
      : name_(name),
        files_(std::move(files)),
        fps_(opts.image_fps > 0 ? opts.image_fps : 30),
        realtime_(opts.realtime),
        opts_(opts) {
    if (files_.empty()) throw Error(name + ": folder holds no images");
    const cv::Mat first = Load(0);
    width_ = first.cols;
    height_ = first.rows;
  }

  bool Read(VideoFrame* f) override {
    if (start_ == Clock::time_point()) start_ = Clock::now();
    // An image that cannot be read is skipped (a folder of 1000 frames is
    // not lost to one bad file); the folder's end reports how many.
    while (next_ < files_.size()) {
      try {
        f->bgr = Load(next_);
      } catch (const Error& e) {
        if (skipped_++ == 0) first_bad_ = e.what();
        ++next_;
        continue;
      }
      f->index = static_cast<int64_t>(++next_);
      f->t = (f->index - 1) / fps_;
      ++decoded_;
      if (realtime_) PaceTo(start_, f->t);
      return true;
    }
    if (!at_end_ && skipped_ > 0) {
      LogLine(opts_, name_ + ": damaged folder: read " + std::to_string(decoded_) + " of its " +
                         std::to_string(files_.size()) +
                         " images (first unreadable: " + first_bad_ + ")");
    }
    at_end_ = true;
    return false;
  }

  DecodeStats decode_stats() const override {
    DecodeStats s;
    s.expected = static_cast<int64_t>(files_.size());
    s.decoded = decoded_;
    s.damaged = skipped_;
    s.at_end = at_end_;
    return s;
  }

  bool ReadAt(int64_t index, VideoFrame* f) override {
    if (index < 1 || index > static_cast<int64_t>(files_.size())) return false;
    f->bgr = Load(static_cast<size_t>(index - 1));
    f->index = index;
    f->t = (index - 1) / fps_;
    next_ = static_cast<size_t>(index);
    return true;
  }

  double fps() const override { return fps_; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  int64_t frame_count() const override { return static_cast<int64_t>(files_.size()); }
  int64_t dropped() const override { return 0; }
  bool live() const override { return false; }
  const std::string& name() const override { return name_; }

 private:
  cv::Mat Load(size_t i) const {
    cv::Mat m = cv::imread(files_[i], cv::IMREAD_COLOR);
    if (m.empty()) throw Error(files_[i] + ": cannot read image (corrupt or unsupported)");
    return m;
  }

  std::string name_;
  std::vector<std::string> files_;
  double fps_;
  bool realtime_;
  VideoSourceOptions opts_;
  size_t next_ = 0;
  int64_t decoded_ = 0, skipped_ = 0;
  bool at_end_ = false;
  std::string first_bad_;
  int width_ = 0, height_ = 0;
  Clock::time_point start_{};
};

// A camera device or network stream: frames come at the sender's pace.
class LiveSource : public VideoSource {
 public:
  LiveSource(const std::string& uri, bool is_device) : name_(uri) {
    const bool ok = is_device ? cap_.open(std::stoi(uri)) : cap_.open(uri, cv::CAP_FFMPEG);
    if (!ok || !cap_.isOpened()) throw Error(uri + ": cannot open camera or stream");
    if (!cap_.read(first_) || first_.empty()) throw Error(uri + ": stream yields no frame");
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0 && fps_ < 1000)) fps_ = 30;
    width_ = first_.cols;
    height_ = first_.rows;
    start_ = Clock::now();
  }

  bool Read(VideoFrame* f) override {
    if (!first_.empty()) {
      f->bgr = first_;
      first_ = cv::Mat();
    } else if (!cap_.read(f->bgr) || f->bgr.empty()) {
      return false;
    }
    f->index = ++pos_;
    f->t = std::chrono::duration<double>(Clock::now() - start_).count();
    return true;
  }
  bool ReadAt(int64_t, VideoFrame*) override { return false; }
  double fps() const override { return fps_; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  int64_t frame_count() const override { return -1; }
  int64_t dropped() const override { return 0; }
  bool live() const override { return true; }
  const std::string& name() const override { return name_; }

 private:
  std::string name_;
  cv::VideoCapture cap_;
  cv::Mat first_;
  double fps_ = 30;
  int width_ = 0, height_ = 0;
  int64_t pos_ = 0;
  Clock::time_point start_;
};

// Decodes `inner` on a background thread and hands out only the newest
// frame, so a slow consumer never falls behind the video.
class LatestOnlySource : public VideoSource {
 public:
  explicit LatestOnlySource(std::unique_ptr<VideoSource> inner) : inner_(std::move(inner)) {
    worker_ = std::thread([this] { Run(); });
  }
  ~LatestOnlySource() override {
    stop_ = true;
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  bool Read(VideoFrame* f) override {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return fresh_ || eof_; });
    if (!fresh_) {
      if (!error_.empty()) {
        const std::string e = error_;
        error_.clear();
        throw Error(e);
      }
      return false;
    }
    *f = std::move(slot_);
    fresh_ = false;
    return true;
  }
  bool ReadAt(int64_t, VideoFrame*) override { return false; }
  double fps() const override { return inner_->fps(); }
  int width() const override { return inner_->width(); }
  int height() const override { return inner_->height(); }
  int64_t frame_count() const override { return inner_->frame_count(); }
  int64_t dropped() const override { return dropped_.load(); }
  DecodeStats decode_stats() const override {
    std::lock_guard<std::mutex> lock(mu_);  // the worker copies them after each read
    DecodeStats s = inner_stats_;
    return s;
  }
  bool live() const override { return true; }
  const std::string& name() const override { return inner_->name(); }

 private:
  void Run() {
    VideoFrame f;
    while (!stop_) {
      bool ok = false;
      std::string err;
      try {
        ok = inner_->Read(&f);
      } catch (const std::exception& e) {
        err = e.what();
      }
      std::lock_guard<std::mutex> lock(mu_);
      inner_stats_ = inner_->decode_stats();
      if (!ok) {
        eof_ = true;
        error_ = err;
        cv_.notify_all();
        return;
      }
      if (fresh_) ++dropped_;  // the consumer never saw the previous frame
      slot_ = std::move(f);
      f = VideoFrame();
      fresh_ = true;
      cv_.notify_all();
    }
  }

  std::unique_ptr<VideoSource> inner_;
  mutable std::mutex mu_;
  DecodeStats inner_stats_;  // copied after every inner read
  std::condition_variable cv_;
  VideoFrame slot_;
  bool fresh_ = false, eof_ = false;
  std::string error_;
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> dropped_{0};
  std::thread worker_;
};

}  // namespace

bool IsImagePath(const std::string& path) {
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" || ext == ".tif" ||
         ext == ".tiff" || ext == ".webp";
}

std::unique_ptr<VideoSource> OpenVideoSource(const std::string& uri,
                                             const VideoSourceOptions& opts) {
  namespace fs = std::filesystem;
  if (uri.empty()) throw Error("video source: empty name");
  std::unique_ptr<VideoSource> src;
  const bool is_device = std::all_of(
      uri.begin(), uri.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
  std::error_code ec;
  if (is_device && !fs::exists(uri, ec)) {
    src = std::make_unique<LiveSource>(uri, true);
  } else if (uri.find("://") != std::string::npos) {
    src = std::make_unique<LiveSource>(uri, false);
  } else if (fs::is_directory(uri, ec)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(uri, ec)) {
      if (e.is_regular_file() && IsImagePath(e.path().string())) files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    src = std::make_unique<ImageSource>(uri, std::move(files), opts);
  } else if (IsImagePath(uri)) {
    RequireRegularFile(uri, "image file");
    src = std::make_unique<ImageSource>(uri, std::vector<std::string>{uri}, opts);
  } else {
    src = std::make_unique<FileSource>(uri, opts);
  }
  if (opts.latest_only) src = std::make_unique<LatestOnlySource>(std::move(src));
  return src;
}

}  // namespace doac
