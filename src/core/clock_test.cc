#include "core/clock.h"

#include <gtest/gtest.h>

namespace doac {
namespace {

TEST(ManualClock, SleepMovesTimeForwardWithoutBlocking) {
  ManualClock c(5.0);
  EXPECT_DOUBLE_EQ(c.Now(), 5.0);
  c.SleepUntil(7.5);
  EXPECT_DOUBLE_EQ(c.Now(), 7.5);
  c.SleepUntil(6.0);  // in the past: no change
  EXPECT_DOUBLE_EQ(c.Now(), 7.5);
  c.SleepFor(0.25);
  EXPECT_DOUBLE_EQ(c.Now(), 7.75);
  EXPECT_EQ(c.sleeps(), 3);
}

TEST(ManualClock, AdvanceIgnoresNegativeSteps) {
  ManualClock c;
  c.Advance(1.5);
  c.Advance(-10);
  EXPECT_DOUBLE_EQ(c.Now(), 1.5);
}

TEST(RealClock, IsMonotonicAndSleepUntilThePastReturnsAtOnce) {
  RealClock* c = RealClock::Default();
  const double a = c->Now();
  c->SleepUntil(a - 100);
  EXPECT_GE(c->Now(), a);
}

}  // namespace
}  // namespace doac
