// The real-time loop of a simulated drone served to a live controller
// (`doac sim-vehicle`): each tick it answers the link while it waits for the
// wall clock, then advances the world by one tick. SimAutopilot (MAVLink)
// and SimAnafi (ARSDK) both run on it.
#ifndef DOAC_SIMLINK_PACED_RUN_H_
#define DOAC_SIMLINK_PACED_RUN_H_

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

namespace doac {

// A simulated drone at or below this altitude is on the ground (the world
// keeps its skids 0.5 m up). Shared by SimAutopilot, SimAnafi and
// SimWildBridge.
constexpr double kSimGroundAltM = 0.6;

// Until `stop`: service(wait_ms) answers the link for up to wait_ms (the time
// left to the tick), then after the tick service(0) and step(dt), with
// dt = 1 / rate_hz.
template <class Service, class Step>
void RunPaced(const std::atomic<bool>& stop, double rate_hz, Service service, Step step) {
  using namespace std::chrono;
  const double dt = 1.0 / rate_hz;
  auto next = steady_clock::now();
  while (!stop) {
    next += duration_cast<steady_clock::duration>(duration<double>(dt));
    const int wait_ms = static_cast<int>(
        std::max<int64_t>(0, duration_cast<milliseconds>(next - steady_clock::now()).count()));
    service(wait_ms);  // answers commands promptly while waiting for the tick
    std::this_thread::sleep_until(next);
    service(0);
    step(dt);
  }
}

}  // namespace doac

#endif  // DOAC_SIMLINK_PACED_RUN_H_
