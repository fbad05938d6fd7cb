// Chaos for software in the loop: faults injected at random, from a seed,
// into a SITL flight (the simulated drone, MAVLink's SimAutopilot or
// ARSDK's SimAnafi, and what the mission around it reads), each matched with
// the failsafe supervisor's answer and timed.
//
// One fault at a time: after a quiet gap drawn from the rates (a Poisson
// process over the flight clock), one fault starts, lasts its drawn time,
// is cleared, and the next gap starts only once the supervisor is back to
// "continue" (or the sortie ended), so every answer is the answer to one
// fault. Faults and how they are injected (the drone's side through
// ChaosTarget, simlink/chaos_target.h, which maps each to the link's own
// means):
//
//   link_lost        the drone stops transmitting for a while
//   position_lost    the drone reports no position for a while (MAVLink: no
//                    position messages; Anafi: PositionChanged without fix)
//   video_stall      no video frame reaches the mission (video_stalled())
//   corrupt_frames   frames that fail to decode (frame_corrupt(); the
//                    source reports video_error and drops them)
//   disk_full        capture writes fail for a while (set_disk_full hook);
//                    timed from the write that failed (OnWriterFront), or
//                    from the disk going full while a write was under way;
//                    sink_error is latched, so the sortie then ends
//   pilot_takeover   the pilot takes the sticks (MAVLink: the RC mode
//                    switch; Anafi: the SkyController's piloting source),
//                    then the operator re-engages (take_reengage()) after
//                    the drawn time
//   battery_low      battery 15 %; the drone returns, the sortie ends
//   battery_critical battery 5 %; the drone lands, the sortie ends
//
// Times are on the flight clock: the sum of the sorties' sim times.
#ifndef DOAC_SIMLINK_CHAOS_H_
#define DOAC_SIMLINK_CHAOS_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/config.h"  // Json
#include "simlink/chaos_target.h"
#include "vehicle/failsafe.h"

namespace doac {

enum class ChaosFault {
  kLinkLost,
  kPositionLost,
  kVideoStall,
  kCorruptFrames,
  kDiskFull,
  kPilotTakeover,
  kBatteryLow,
  kBatteryCritical,
  kCount,  // not a fault
};
// "link_lost", "position_lost", ...
const char* ChaosFaultName(ChaosFault f);

// The link the chaos flight flies over, which sets the drone's answers.
enum class ChaosLink {
  kMavlink,  // doac's MavlinkVehicle and the simulated PX4 / ArduPilot
  kArsdk,    // doac's AnafiVehicle and the simulated Anafi behind a SkyController
};
// "mavlink", "arsdk".
const char* ChaosLinkName(ChaosLink link);

// What the supervisor must do for a fault, and by when (docs/flight.md's
// fault tables: MAVLink's "Fault table (software in the loop)", the Anafi's
// "Fault table (Anafi)"; disk_full has no row there: its bound is this
// code's).
struct ChaosExpectation {
  std::string action;               // "hold", "return", "land", "yield"
  std::vector<std::string> causes;  // any of these FailsafeConditionName()s
  double bound_s = 0;               // fault (or first failing write) -> action
};
ChaosExpectation ChaosExpected(ChaosFault f, ChaosLink link = ChaosLink::kMavlink);

struct ChaosConfig {
  uint64_t seed = 1;
  ChaosLink link = ChaosLink::kMavlink;  // the expectations' link
  // Faults per hour of flight, by ChaosFault.
  std::array<double, static_cast<int>(ChaosFault::kCount)> per_hour = {20, 20, 20, 20, 6, 10, 4, 3};
  // How long each fault lasts (s), drawn uniformly in [min, max]; for a
  // takeover, the time until the operator re-engages. Battery faults are
  // instantaneous.
  std::array<double, static_cast<int>(ChaosFault::kCount)> min_s = {2, 2, 1, 0.3, 20, 2, 0, 0};
  std::array<double, static_cast<int>(ChaosFault::kCount)> max_s = {8, 8, 5, 2, 60, 10, 0, 0};
  double start_grace_s = 5;  // after each sortie's start, no fault
  double settle_s = 2;       // after the supervisor is back to continue, no fault
  // A takeover's re-engage must have put doac back in control within this
  // (s).
  double answer_window_s = 5;
};

// One injected fault and what answered it.
struct ChaosInjection {
  ChaosFault fault = ChaosFault::kCount;
  int sortie = 0;
  double t_inject = 0;   // flight clock
  double t_trigger = 0;  // when the fault bit: t_inject, or the failing write (disk)
  double t_clear = -1;   // when it was undone (-1: still on, or instantaneous)
  double duration_s = 0;
  bool exercised = true;  // disk_full: a capture was written while full
  double t_action = -1;   // the supervisor's matching action (flight clock)
  std::string action, cause;
  double t_reengage = -1;         // takeover: the operator's re-engage
  double t_back_in_control = -1;  // takeover: doac in control again (ChaosTarget::InControl)
  // The monotonic clock at injection, trigger and action (disk_full is
  // timed on it: the capture writer is not in lockstep).
  double wall_inject = 0, wall_trigger = 0, wall_action = -1;
  bool answered() const { return t_action >= 0; }
  // Flight clock; disk_full: monotonic clock.
  double time_to_action() const {
    return fault == ChaosFault::kDiskFull ? wall_action - wall_trigger : t_action - t_trigger;
  }
};

class ChaosInjector {
 public:
  explicit ChaosInjector(const ChaosConfig& cfg);

  // A sortie starts at flight time `flight_t0` with a fresh drone (null:
  // no vehicle faults take effect); `set_disk_full(true/false)` makes
  // capture writes fail / work again.
  void BeginSortie(ChaosTarget* drone, double flight_t0, std::function<void(bool)> set_disk_full);
  // Before each world step, on the loop's thread, at the world's time.
  void Tick(double world_t);
  // The sortie is over and its drone gone: undoes a fault still on (the
  // disk) without touching the drone again.
  void EndSortie();

  // The supervisor's log (its event times on the sortie's world clock).
  void OnFailsafe(const FailsafeEvent& e);
  // A capture was handed to the writer at world time t.
  void OnCapture(double world_t);
  // Each tick: when the writer began the oldest capture not yet on disk
  // (world time and monotonic clock: its queueing or the previous one's
  // completion, whichever came later); negative when none is waiting. Captures are written in
  // order on the wall clock, behind the lockstep world, so a full disk is
  // timed from the write that failed: this one, or the disk going full.
  void OnWriterFront(double world_t, double wall_s);

  // For the mission's frame source and loop.
  bool video_stalled() const { return active_ == ChaosFault::kVideoStall; }
  bool frame_corrupt() const { return active_ == ChaosFault::kCorruptFrames; }
  bool disk_full() const { return active_ == ChaosFault::kDiskFull; }
  // The loop's re-engage flag (MissionLoopOptions::reengage).
  std::atomic<bool>* reengage_flag() { return &reengage_; }
  // Set when the sortie should end (a latched sink_error was answered and
  // the disk is back): the loop's stop flag.
  const std::atomic<bool>* stop_flag() const { return &stop_; }

  const std::vector<ChaosInjection>& injections() const { return injections_; }
  // Supervisor actions that answered no injected fault (e.g. the battery
  // running low on its own), as "t cause action".
  const std::vector<std::string>& unprompted() const { return unprompted_; }
  // Per fault: injected, exercised, answered, within bound, max / mean time
  // to action, bound; plus re-engage times and the unprompted actions.
  Json Summary() const;
  // True when every exercised injection was answered within its bound.
  bool AllWithinBounds() const;

 private:
  double Now() const { return flight_t0_ + world_t_; }
  void Start(ChaosFault f);
  void Clear();
  void ScheduleNext();

  ChaosConfig cfg_;
  std::mt19937_64 rng_;
  ChaosTarget* drone_ = nullptr;
  std::function<void(bool)> set_disk_full_;
  int sortie_ = 0;
  double flight_t0_ = 0, world_t_ = 0;
  double next_fault_t_ = 0;  // flight clock; < 0: waiting for the supervisor
  ChaosFault active_ = ChaosFault::kCount;
  ChaosFault next_ = ChaosFault::kCount;
  double clear_at_ = 0;
  int current_ = -1;  // index into injections_ of the newest fault
  bool supervisor_continue_ = true;
  bool may_command_ = true;
  bool stop_pending_ = false;     // sink_error latched: stop once the disk is back
  double writer_front_t_ = -1e9;  // flight clock; < -1e8: the writer is idle
  double writer_front_wall_ = -1e9;
  double settled_since_ = 0;
  std::atomic<bool> reengage_{false};
  std::atomic<bool> stop_{false};
  std::vector<ChaosInjection> injections_;
  std::vector<std::string> unprompted_;
};

}  // namespace doac

#endif  // DOAC_SIMLINK_CHAOS_H_
