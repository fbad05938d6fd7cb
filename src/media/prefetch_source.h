// Decode-ahead for recorded video: a VideoSource decorator that decodes its
// source on its own thread, a few frames ahead of the consumer, so decoding
// overlaps inference instead of adding to it.
//
// With `every_n` = K it hands out only frames 1, 1+K, 1+2K, ... Each frame
// keeps its own index and timestamp from the source, so whatever consumes
// them (a trace, the mission) sees the real time of every frame it gets.
//
//   auto src = std::make_unique<PrefetchSource>(OpenVideoSource(path),
//                                               PrefetchOptions{/*every_n=*/3});
//   VideoFrame f;
//   while (src->Read(&f)) Process(f);   // f.index = 1, 4, 7, ...
//
// Unlike latest_only (video_source.h) nothing is ever dropped but the frames
// every_n skips: the decoder waits when `depth` frames are queued.
#ifndef DOAC_MEDIA_PREFETCH_SOURCE_H_
#define DOAC_MEDIA_PREFETCH_SOURCE_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "media/video_source.h"

namespace doac {

struct PrefetchOptions {
  int every_n = 1;  // hand out frames 1, 1+N, 1+2N, ... (N >= 1)
  int depth = 4;    // frames decoded ahead of the consumer (>= 1)
};

class PrefetchSource : public VideoSource {
 public:
  // Starts decoding `inner` at once. Throws doac::Error when every_n or
  // depth is below 1.
  PrefetchSource(std::unique_ptr<VideoSource> inner, const PrefetchOptions& opts);
  // Stops the decoder thread and waits for it.
  ~PrefetchSource() override;
  PrefetchSource(const PrefetchSource&) = delete;
  PrefetchSource& operator=(const PrefetchSource&) = delete;

  // The next frame every_n keeps. An error the source threw while decoding
  // ahead is rethrown here, after the frames decoded before it.
  bool Read(VideoFrame* frame) override;
  // Any frame of the source (every_n does not apply), fetched between two
  // reads of the decoder thread; the decoder then goes on where it was.
  bool ReadAt(int64_t index, VideoFrame* frame) override;

  double fps() const override { return inner_->fps(); }
  int width() const override { return inner_->width(); }
  int height() const override { return inner_->height(); }
  int64_t frame_count() const override { return inner_->frame_count(); }
  int64_t dropped() const override { return inner_->dropped(); }
  bool live() const override { return inner_->live(); }
  const std::string& name() const override { return inner_->name(); }
  // The inner source's counts; complete once Read has returned false.
  DecodeStats decode_stats() const override;

  // Frames decoded so far, including those every_n skipped.
  int64_t decoded() const;

 private:
  void Decode();

  const std::unique_ptr<VideoSource> inner_;
  const PrefetchOptions opts_;

  mutable std::mutex mu_;  // guards everything below but inner_ and last_index_
  std::condition_variable cv_;
  std::deque<VideoFrame> queue_;
  int64_t decoded_ = 0;
  bool eof_ = false;
  bool stop_ = false;
  std::string error_;  // what the source threw; rethrown once by Read

  mutable std::mutex inner_mu_;  // serialises the decoder's reads and ReadAt on inner_
  int64_t last_index_ = 0;       // the last frame the decoder read (under inner_mu_)

  std::thread worker_;  // last: starts after everything above exists
};

}  // namespace doac

#endif  // DOAC_MEDIA_PREFETCH_SOURCE_H_
