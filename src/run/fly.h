// Live flight: video in, commands out, at camera rate (`doac fly`). The
// mission runs through the one mission loop (run/mission_loop.h) with a
// LiveSource (run/live_source.h: newest frame only, telemetry stamped at
// frame arrival, detector and pose pipelined on two threads or serial),
// decisions between perceived frames on the tracker's predicted boxes
// (MissionLoopOptions::predict), and the vehicle behind the FailsafeSupervisor (every fault
// -> continue / hold / return / land, pilot takeover -> stop commanding) and
// the command path (range estimate, SafetyLimiter). Take-off (--takeoff) is
// a supervised phase (vehicle/takeoff.h) with the same limiter, supervisor
// and signals. Capture files are written off the control thread by a sink
// that never blocks it. No thread error ends the process: video errors
// hold, a control-loop error hovers and ends the flight with its summary.
//
// Outputs under out_dir: events.csv, captures/ and safety.csv (as every
// mission writes them), latency.csv (frame_idx, arrival_s, perceived_ms,
// command_ms, dropped_before), failsafe.log (every failsafe raise, clear and
// action with its cause) and fly_summary.json.
#ifndef DOAC_RUN_FLY_H_
#define DOAC_RUN_FLY_H_

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "media/video_source.h"
#include "perception/perceiver.h"
#include "run/mission_loop.h"
#include "vehicle/vehicle.h"

namespace doac {

struct FlyOptions {
  std::string vehicle_url = "sim";  // OpenVehicle URL ("sim": simlink's SimVehicle)
  std::string video;                // rtsp://..., camera index, or a file (played in real time)
  PerceptionOptions perception;
  std::string profile = "orbit";  // mission profile
  Json config = Json::object();
  std::string out_dir = "fly_out";
  double control_hz = 30;
  // Perception: the detector and pose stages pipelined on two threads
  // (--pipeline split, the default) or one after the other on one
  // (serial). LiveSourceConfig::pipelined.
  bool pipelined = true;
  // Between perceived frames the controller decides on its tracker's boxes
  // predicted to each tick (--no-predict: hold the last command).
  // MissionLoopOptions::predict.
  bool predict = true;
  std::optional<double> takeoff_alt_m;       // set: arm, take control and climb first
  double max_seconds = 0;                    // > 0: stop after this long
  bool status_line = false;                  // live status on stderr (a terminal)
  double budget_ms = 33;                     // per-frame latency budget the summary compares with
  size_t image_history = 90;                 // perceived frames kept for captures of earlier frames
  const std::atomic<bool>* stop = nullptr;   // set by SIGINT / SIGTERM
  const std::atomic<bool>* abort = nullptr;  // operator abort: hover, mission paused
  std::atomic<bool>* reengage = nullptr;     // set by SIGUSR2: re-engage after a pilot takeover
  // Test hooks: supply the vehicle / perceiver / video instead of opening
  // them, and watch the mission.
  std::function<std::unique_ptr<Vehicle>()> make_vehicle;
  std::function<std::unique_ptr<Perceiver>()> make_perceiver;
  std::function<std::unique_ptr<VideoSource>()> make_video;
  std::vector<MissionObserver*> observers;
  // Called once before the mission flies, with the opened vehicle and the
  // loop options: a front end adds observers (the live web view, the ground
  // station) that need the vehicle's status.
  std::function<void(Vehicle*, MissionLoopOptions*)> customize;
};

struct FlySummary {
  int64_t frames_in = 0;             // frames the capture thread read
  int64_t frames_dropped = 0;        // skipped because perception was busy (+ source drops)
  int64_t frames_processed = 0;      // perceived and given to the controller
  int64_t frames_late = 0;           // arrived over a frame period behind their timestamps
  std::string perception = "split";  // the pipeline: "split" or "serial"
  bool predict = true;
  int64_t decisions = 0;            // controller decisions: frames stepped on + predictions
  int64_t predicted_decisions = 0;  // of those, predictions between frames
  double decisions_per_s = 0;
  // Arrival of the perceived frame behind each decision to its command.
  double perception_age_p50_ms = -1, perception_age_p99_ms = -1;
  int64_t commands = 0;        // setpoints handed to the vehicle
  int64_t hover_commands = 0;  // of those, forced to hover by a watchdog
  int captures = 0;
  double latency_p50_ms = -1, latency_p99_ms = -1, latency_max_ms = -1;
  double perception_p50_ms = -1;  // detector + pose per frame
  double over_budget_frac = 0;    // share of frames above budget_ms
  double seconds = 0;
  // "video_end", "signal", "max_seconds", "done", "failsafe_return", "failsafe_land",
  // "control_error", "perception_error".
  std::string end_reason;
  std::string watchdogs;         // every SafetyFlag name seen, "|"-joined
  std::string failsafe;          // every failsafe action and condition seen, "|"-joined
  std::string error;             // what ended a flight with an error ("" otherwise)
  int64_t captures_dropped = 0;  // the capture sink had no room (a slow disk)
  int64_t video_errors = 0;      // reads that threw (the flight held)
  Json ToJson() const;
};

// Runs until the video ends, `stop` is set, the mission is done, the
// supervisor hands the vehicle to the autopilot (return / land) or
// max_seconds pass; then hovers, flushes and closes every log and writes
// fly_summary.json. Throws doac::Error for bad input (video, models, vehicle
// URL, config, --takeoff), a refused or interrupted take-off, and, after the
// summary is written, for a perception or control-loop error.
FlySummary RunFly(const FlyOptions& opts);

// Percentile (0..100) of `v` by linear interpolation; -1 when empty.
double LatencyPercentile(std::vector<double> v, double pct);

}  // namespace doac

#endif  // DOAC_RUN_FLY_H_
