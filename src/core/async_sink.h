// A sink for records written during a flight (log lines, captures) that
// never blocks the thread that posts to it.
//
// Jobs run in order on one background thread. Post() only queues: when the
// queue is full (a slow or stalled disk) the job is dropped and counted,
// never waited for. A job that throws is the sink's error: the first one is
// kept (error()), later failures are counted, and the flight loop hands the
// error to its FailsafeSupervisor (sink_error: hold).
//
//   AsyncSinkOptions o;
//   o.name = "captures";
//   AsyncSink sink(o);
//   if (!sink.Post([rec] { WriteCapture(rec); })) { /* dropped */ }
//   if (sink.failed()) supervisor.Report(kSinkError, sink.error());
//   sink.Flush();  // at the end of the flight
#ifndef DOAC_CORE_ASYNC_SINK_H_
#define DOAC_CORE_ASYNC_SINK_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace doac {

struct AsyncSinkOptions {
  size_t max_queue = 64;      // jobs waiting; more are dropped
  std::string name = "sink";  // for the error message: "<name>: <what>"
};

class AsyncSink {
 public:
  explicit AsyncSink(AsyncSinkOptions opts = {});
  // Runs every queued job (Flush), then stops the thread.
  ~AsyncSink();
  AsyncSink(const AsyncSink&) = delete;
  AsyncSink& operator=(const AsyncSink&) = delete;

  // Queues `job`; never blocks on the job or the disk. Returns false and
  // counts a drop when the queue is full or the sink is closed.
  bool Post(std::function<void()> job);
  // Waits until every queued job has run. Returns false when any failed.
  bool Flush();

  bool failed() const;
  // "<name>: <first error>", or "" when none failed.
  std::string error() const;
  uint64_t dropped() const;
  uint64_t failures() const;
  uint64_t done() const;  // jobs that ran without throwing

 private:
  void Loop();

  const AsyncSinkOptions opts_;
  mutable std::mutex mu_;
  std::condition_variable wake_, idle_;
  std::deque<std::function<void()>> queue_;
  bool running_ = false;  // a job is executing
  bool closed_ = false;
  std::string error_;
  uint64_t dropped_ = 0, failures_ = 0, done_ = 0;
  std::thread thread_;
};

}  // namespace doac

#endif  // DOAC_CORE_ASYNC_SINK_H_
