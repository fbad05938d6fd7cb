#include "core/async_sink.h"

#include <exception>

namespace doac {

AsyncSink::AsyncSink(AsyncSinkOptions opts) : opts_(std::move(opts)) {
  thread_ = std::thread([this] { Loop(); });
}

AsyncSink::~AsyncSink() {
  Flush();
  {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool AsyncSink::Post(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_ || queue_.size() >= opts_.max_queue) {
      ++dropped_;
      return false;
    }
    queue_.push_back(std::move(job));
  }
  wake_.notify_one();
  return true;
}

bool AsyncSink::Flush() {
  std::unique_lock<std::mutex> lock(mu_);
  idle_.wait(lock, [this] { return queue_.empty() && !running_; });
  return error_.empty();
}

void AsyncSink::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    wake_.wait(lock, [this] { return closed_ || !queue_.empty(); });
    if (queue_.empty()) return;  // closed and drained
    std::function<void()> job = std::move(queue_.front());
    queue_.pop_front();
    running_ = true;
    lock.unlock();
    std::string what;
    bool ok = true;
    try {
      job();
    } catch (const std::exception& e) {
      ok = false;
      what = e.what();
    } catch (...) {
      ok = false;
      what = "unknown error";
    }
    lock.lock();
    running_ = false;
    if (ok) {
      ++done_;
    } else {
      ++failures_;
      if (error_.empty()) error_ = opts_.name + ": " + what;
    }
    if (queue_.empty()) idle_.notify_all();
  }
}

bool AsyncSink::failed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return !error_.empty();
}

std::string AsyncSink::error() const {
  std::lock_guard<std::mutex> lock(mu_);
  return error_;
}

uint64_t AsyncSink::dropped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return dropped_;
}

uint64_t AsyncSink::failures() const {
  std::lock_guard<std::mutex> lock(mu_);
  return failures_;
}

uint64_t AsyncSink::done() const {
  std::lock_guard<std::mutex> lock(mu_);
  return done_;
}

}  // namespace doac
