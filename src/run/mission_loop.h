// The one mission loop. Replay, the in-process simulator, software in the
// loop and live flight all run a mission through RunMission:
//
//   FrameSource -> Controller -> CommandPath (range estimate, SafetyLimiter)
//               -> Vehicle
//
// and write the same records from it into out_dir:
//
//   events.csv   one row per frame the controller saw (run/events_log.h)
//   captures/    one record per capture (run/capture_record.h + CaptureWriter)
//   safety.csv   every tick the SafetyLimiter changed the command (with a vehicle)
//   roster.json  the herd roster, for profiles that keep one (mission/herd_roster.h)
//
// Each tick: the source yields (maybe) a perceived frame; the controller
// steps on it unless the mission is paused (operator abort, lost link) or
// finished; the newest command goes through the command path to the
// vehicle; captures are built from the frame their decision names; then
// every observer sees the tick. Without a vehicle (replay) the commands are
// logged, not flown.
//
//   MissionLoopOptions o;
//   o.make_controller = [&] { return MakeController("orbit", cfg); };
//   o.vehicle = &plant.vehicle();
//   o.observers = {&truth};
//   MissionResult r = RunMission(&source, o);
#ifndef DOAC_RUN_MISSION_LOOP_H_
#define DOAC_RUN_MISSION_LOOP_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "identify/appearance_service.h"
#include "media/capture_writer.h"
#include "mission/controller.h"
#include "run/capture_record.h"
#include "run/command_path.h"
#include "run/frame_source.h"
#include "vehicle/failsafe.h"
#include "vehicle/safety.h"
#include "vehicle/vehicle.h"

namespace doac {

// One tick as an observer sees it.
struct FrameEvent {
  double now_s = 0;                          // loop clock
  int64_t tick = 0;                          // from 1
  const Observation* observation = nullptr;  // the new perceived frame; null on ticks without
  // The controller's decision; null when it decided nothing this tick.
  const ControlOutput* output = nullptr;
  // The decision was a prediction (MissionLoopOptions::predict): no new
  // frame, the tracker's boxes moved to this tick; it never captures.
  bool predicted = false;
  Telemetry telemetry;                 // the vehicle's newest (replay: the frame's)
  const SafetyResult* sent = nullptr;  // what went to the vehicle; null without one
  double latency_ms = -1;              // as in events.csv; -1 when the controller did not step
  // With a decision: loop clock from the arrival (available_s) of the
  // perceived frame behind it to its command; -1 without one.
  double perception_age_ms = -1;
  // The herd roster (Controller::RosterJson), on the ticks it was taken
  // anew: when it changed, at most once a second and at every capture
  // (what roster.json holds); null on other ticks.
  const Json* roster = nullptr;
};

// A capture as written.
struct MissionCapture {
  CaptureDecision decision;
  CaptureRecord record;  // of frame decision.frame_idx
  CaptureFiles files;    // image paths empty when there was no image
  int64_t fired_at = 0;  // the frame the controller decided it on
};

struct MissionResult {
  int64_t ticks = 0;             // loop iterations
  int64_t frames_perceived = 0;  // observations the source delivered
  int64_t frames = 0;            // frames the controller stepped on
  int64_t decisions = 0;         // frames stepped on plus predicted decisions
  int64_t predicted = 0;         // of those, predictions (MissionLoopOptions::predict)
  int64_t last_frame_idx = 0;    // the newest of those
  int64_t commands = 0;          // commands sent to the vehicle
  int64_t hover_commands = 0;    // of those, forced to zero by a watchdog
  int64_t limited_ticks = 0;     // the limiter changed the command (stale perception aside)
  int64_t captures_dropped = 0;  // async_captures: captures the sink had no room for
  unsigned flags_seen = 0;       // every SafetyFlag raised
  std::vector<MissionCapture> captures;
  std::vector<double> latency_ms;       // per stepped frame (events.csv latency_ms)
  std::vector<double> perception_ms;    // per observation: available -> perceived
  std::vector<double> decision_age_ms;  // per decision: FrameEvent::perception_age_ms
  // The source's (EndReason), "signal", "max_seconds", "done", "failsafe_return" /
  // "failsafe_land" (the supervisor handed the vehicle to the autopilot),
  // "control_error" (hold_on_error: the loop threw; `error` says what).
  std::string end_reason;
  std::string error;
  std::string failsafe;  // every failsafe action and condition seen, "|"-joined
  // The herd roster at the end (Controller::RosterJson); null without one.
  Json roster;
  // MissionLoopOptions::appearance: verdicts handed to the controller, and
  // questions that had no image or found the matcher full.
  int64_t appearance_verdicts = 0, appearance_skipped = 0;
  double seconds = 0;  // loop clock from start to end
};

// Pluggable watchers of a mission (the simulator's ground truth, a live
// view, flight logs). Called on the loop's thread, in list order.
class MissionObserver {
 public:
  virtual ~MissionObserver() = default;
  // Every tick, after the command was sent and before the source moves on.
  virtual void OnFrame(const FrameEvent& e) { (void)e; }
  // Every capture, after its files are written (or queued, async).
  virtual void OnCapture(const MissionCapture& c) { (void)c; }
  // Once, after the last tick and after every log is flushed.
  virtual void OnEnd(const MissionResult& r) { (void)r; }
};

// What to do when the controller reports Done().
enum class WhenDone {
  kStop,     // end the mission (replay; live flight)
  kHover,    // keep ticking with zero commands (simulation: every policy flies the same time)
  kRestart,  // start a fresh controller (sim.restart_when_done)
};

struct MissionLoopOptions {
  std::function<std::unique_ptr<Controller>()> make_controller;  // required
  Vehicle* vehicle = nullptr;      // null: commands are logged, not flown (replay)
  CommandPathConfig command_path;  // used with a vehicle
  WhenDone when_done = WhenDone::kStop;
  std::string out_dir;          // empty: no files at all (Monte Carlo)
  bool write_images = true;     // capture JPEGs when the source has the frame
  bool async_captures = false;  // capture files written off the loop's thread (live)
  CaptureContext capture;       // source name, class names, digest (profile: the controller's)
  double max_seconds = 0;       // > 0: end after this long on the loop clock
  const std::atomic<bool>* stop = nullptr;   // set: end ("signal")
  const std::atomic<bool>* abort = nullptr;  // set: hover, mission paused
  size_t history_frames = 2000;              // frames kept for captures that name an earlier frame
  std::vector<MissionObserver*> observers;
  std::function<void(const std::string&)> log;  // warnings; default stderr
  // With a vehicle every tick asks this supervisor first and a FlightGuard
  // carries out its decision (vehicle/flight_guard.h): hold pauses the
  // mission, return / land end it ("failsafe_return" / "failsafe_land"), a
  // pilot takeover sends nothing until re-engaged. Null: one is made from
  // command_path.safety, logging its events through `log`.
  FailsafeSupervisor* supervisor = nullptr;
  // On a tick without a new frame, while the mission runs, the controller
  // decides on its tracker's boxes predicted to the tick
  // (Controller::Predict; the frames' clock advanced by the loop clock
  // since the arrival of the frame it last stepped on), so commands follow
  // the animals at the tick rate between detections (live flight). A
  // prediction never captures and never counts as perception: the stale-
  // perception watch still ages from the newest perceived frame. Off: the
  // newest command is held until the next frame.
  bool predict = false;
  // Set (e.g. by SIGUSR2) to re-engage after a pilot takeover; cleared here.
  std::atomic<bool>* reengage = nullptr;
  // With a vehicle: a throw inside a tick (a log line, a capture error, an
  // observer) hovers, reports control_error to the supervisor, closes every
  // file and ends the mission with end_reason "control_error" instead of
  // rethrowing (live flight, which still writes its summary).
  bool hold_on_error = false;
  // The appearance check (mission/appearance.h): the controller's questions
  // (ControlOutput::appearance) and the crop of every capture go to this
  // service with their pixels (the source's frame, or ImageOf), and its
  // verdicts come back to the controller (Controller::OnAppearance) at the
  // start of a later tick. Never waited for in flight. Null: no check.
  AppearanceService* appearance = nullptr;
};

// Runs the mission until the source ends or a stop condition holds, then
// hovers the vehicle, flushes every file and calls OnEnd. Throws
// doac::Error for unwritable outputs or a source that fails; the vehicle is
// told to hover first.
MissionResult RunMission(FrameSource* source, const MissionLoopOptions& opts);

}  // namespace doac

#endif  // DOAC_RUN_MISSION_LOOP_H_
