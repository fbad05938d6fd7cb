#include "core/async_sink.h"

#include <gtest/gtest.h>

#include <future>
#include <stdexcept>

namespace doac {
namespace {

TEST(AsyncSink, RunsJobsInOrder) {
  AsyncSink sink;
  std::vector<int> seen;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(sink.Post([&seen, i] { seen.push_back(i); }));
  EXPECT_TRUE(sink.Flush());
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(sink.done(), 5u);
  EXPECT_EQ(sink.dropped(), 0u);
}

// A stalled disk: the first job blocks; Post must still return at once and
// drop what does not fit, and nothing queued is lost once the disk resumes.
TEST(AsyncSink, FullQueueDropsAndCountsInsteadOfBlocking) {
  AsyncSinkOptions o;
  o.max_queue = 2;
  AsyncSink sink(o);
  std::promise<void> started, release;
  std::shared_future<void> go = release.get_future().share();
  int ran = 0;
  ASSERT_TRUE(sink.Post([&] {
    started.set_value();
    go.wait();
    ++ran;
  }));
  started.get_future().wait();  // the writer is now stuck in job 1
  EXPECT_TRUE(sink.Post([&] { ++ran; }));
  EXPECT_TRUE(sink.Post([&] { ++ran; }));
  EXPECT_FALSE(sink.Post([&] { ++ran; }));  // full: dropped, not waited for
  EXPECT_FALSE(sink.Post([&] { ++ran; }));
  EXPECT_EQ(sink.dropped(), 2u);
  release.set_value();
  EXPECT_TRUE(sink.Flush());
  EXPECT_EQ(ran, 3);
}

TEST(AsyncSink, KeepsTheFirstErrorAndCountsFailures) {
  AsyncSinkOptions o;
  o.name = "captures";
  AsyncSink sink(o);
  sink.Post([] { throw std::runtime_error("disk full"); });
  sink.Post([] { throw std::runtime_error("second"); });
  bool later = false;
  sink.Post([&] { later = true; });
  EXPECT_FALSE(sink.Flush());
  EXPECT_TRUE(sink.failed());
  EXPECT_EQ(sink.error(), "captures: disk full");
  EXPECT_EQ(sink.failures(), 2u);
  EXPECT_TRUE(later);  // a failure does not stop later jobs
}

}  // namespace
}  // namespace doac
