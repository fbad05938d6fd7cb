// The one source of time for flight code, injected the way LevelDB injects
// its Env: production code asks a Clock for the time and sleeps through it,
// so a test can hand in a ManualClock and run a flight phase (take-off,
// watchdogs, failsafe timers) instantly and deterministically.
//
//   RealClock* clock = RealClock::Default();
//   double t = clock->Now();            // seconds, monotonic
//   clock->SleepUntil(t + 0.05);        // one control period
//
// Times are seconds on a monotonic scale; only differences mean anything.
#ifndef DOAC_CORE_CLOCK_H_
#define DOAC_CORE_CLOCK_H_

#include <atomic>
#include <chrono>
#include <string>

namespace doac {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds on this clock's monotonic scale. Thread-safe.
  virtual double Now() const = 0;
  // Returns once Now() >= t (at once when t has passed). Thread-safe.
  virtual void SleepUntil(double t) = 0;
  void SleepFor(double seconds) { SleepUntil(Now() + seconds); }
};

// std::chrono::steady_clock, counted from the first use in the process.
class RealClock : public Clock {
 public:
  double Now() const override;
  void SleepUntil(double t) override;
  // The process-wide instance (never destroyed).
  static RealClock* Default();
};

// Time that moves only when told to. SleepUntil(t) does not block: it moves
// the time forward to t, as if the sleep had happened, so a loop paced by
// the clock runs at full speed in a test and each iteration sees the time it
// would have seen in flight.
class ManualClock : public Clock {
 public:
  explicit ManualClock(double start_s = 0) : now_(start_s) {}
  double Now() const override { return now_.load(); }
  void SleepUntil(double t) override;
  // Moves time forward by `dt` seconds (negative values are ignored).
  void Advance(double dt);
  // Number of SleepUntil calls so far (a test can count loop iterations).
  int sleeps() const { return sleeps_.load(); }

 private:
  std::atomic<double> now_;
  std::atomic<int> sleeps_{0};
};

// The wall-clock UTC time as ISO-8601 ("2026-12-16T15:04:05Z"), for records.
std::string UtcNowIso();

// Milliseconds of std::chrono::steady_clock since `t0`: how long a stage
// took, for benchmarks and logs (never for flight timing: that is Clock's).
inline double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace doac

#endif  // DOAC_CORE_CLOCK_H_
