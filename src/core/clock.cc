#include "core/clock.h"

#include <chrono>
#include <ctime>
#include <thread>

namespace doac {

double RealClock::Now() const {
  using Steady = std::chrono::steady_clock;
  static const Steady::time_point start = Steady::now();
  return std::chrono::duration<double>(Steady::now() - start).count();
}

void RealClock::SleepUntil(double t) {
  const double wait = t - Now();
  if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
}

RealClock* RealClock::Default() {
  static RealClock* clock = new RealClock;
  return clock;
}

void ManualClock::SleepUntil(double t) {
  ++sleeps_;
  double cur = now_.load();
  while (t > cur && !now_.compare_exchange_weak(cur, t)) {
  }
}

void ManualClock::Advance(double dt) {
  if (!(dt > 0)) return;
  double cur = now_.load();
  while (!now_.compare_exchange_weak(cur, cur + dt)) {
  }
}

std::string UtcNowIso() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace doac
