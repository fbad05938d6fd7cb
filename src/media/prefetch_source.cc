#include "media/prefetch_source.h"

#include <exception>
#include <utility>

#include "core/error.h"

namespace doac {

PrefetchSource::PrefetchSource(std::unique_ptr<VideoSource> inner, const PrefetchOptions& opts)
    : inner_(std::move(inner)), opts_(opts) {
  if (!inner_) throw Error("prefetch: no source");
  if (opts_.every_n < 1) {
    throw Error("every_n " + std::to_string(opts_.every_n) + ": must be at least 1");
  }
  if (opts_.depth < 1) {
    throw Error("prefetch depth " + std::to_string(opts_.depth) + ": must be at least 1");
  }
  worker_ = std::thread([this] { Decode(); });
}

PrefetchSource::~PrefetchSource() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void PrefetchSource::Decode() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock,
               [&] { return stop_ || eof_ || queue_.size() < static_cast<size_t>(opts_.depth); });
      if (stop_ || eof_) return;
    }
    VideoFrame f;  // fresh each time: a queued frame never shares pixels with the next
    bool ok = false;
    std::string error;
    try {
      std::lock_guard<std::mutex> inner_lock(inner_mu_);
      ok = inner_->Read(&f);
      if (ok) last_index_ = f.index;
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(mu_);
    if (eof_) return;  // ReadAt could not put the source back: it has reported why
    if (!ok) {
      error_ = error;
      eof_ = true;
      cv_.notify_all();
      return;
    }
    ++decoded_;
    if ((f.index - 1) % opts_.every_n == 0) queue_.push_back(std::move(f));
    cv_.notify_all();
  }
}

bool PrefetchSource::Read(VideoFrame* frame) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return !queue_.empty() || eof_; });
  if (queue_.empty()) {
    if (!error_.empty()) {
      std::string e;
      e.swap(error_);
      throw Error(e);
    }
    return false;
  }
  *frame = std::move(queue_.front());
  queue_.pop_front();
  cv_.notify_all();
  return true;
}

bool PrefetchSource::ReadAt(int64_t index, VideoFrame* frame) {
  {
    // Until the decoder has read once, its position could not be put back.
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return decoded_ > 0 || eof_; });
  }
  std::lock_guard<std::mutex> inner_lock(inner_mu_);
  const bool ok = inner_->ReadAt(index, frame);
  if (last_index_ > 0) {
    VideoFrame back;
    if (!inner_->ReadAt(last_index_, &back)) {
      std::lock_guard<std::mutex> lock(mu_);
      if (!eof_) {
        error_ = name() + ": cannot seek back to frame " + std::to_string(last_index_);
        eof_ = true;
        cv_.notify_all();
      }
    }
  }
  return ok;
}

int64_t PrefetchSource::decoded() const {
  std::lock_guard<std::mutex> lock(mu_);
  return decoded_;
}

DecodeStats PrefetchSource::decode_stats() const {
  std::lock_guard<std::mutex> l(inner_mu_);
  return inner_->decode_stats();
}

}  // namespace doac
