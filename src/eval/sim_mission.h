// One closed-loop mission in the simulator: the real mission controller
// (MakeController) flies the simulated drone through the mission loop
// (run/mission_loop.h: range estimate, SafetyLimiter, vehicle), seeing the
// world through the camera and the calibrated perception model; every
// capture is judged against ground truth (run/truth_observer.h).
//
//   Json cfg = SimMissionConfig(base, LoadScenario("herd"), {"sim.duration_s=60"});
//   SimEpisodeResult r = RunSimEpisode({cfg, "orbit", /*seed=*/7, /*out_dir=*/""});
//
// With out_dir set the mission also writes captures/ (JPEG with GPS EXIF +
// crop + JSON, via CaptureWriter), events.csv, captures_truth.csv and
// trajectory.png there; without it nothing is drawn (Monte Carlo).
#ifndef DOAC_EVAL_SIM_MISSION_H_
#define DOAC_EVAL_SIM_MISSION_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "mission/controller.h"
#include "run/mission_loop.h"
#include "run/sim_source.h"
#include "run/truth_observer.h"  // SimCapture
#include "simlink/plant.h"

namespace doac {

// defaults <- base config <- scenario overlay <- each "--set key=value".
Json SimMissionConfig(const Json& base, const Json& scenario,
                      const std::vector<std::string>& overrides);

struct SimEpisodeSpec {
  Json config;         // merged configuration (SimMissionConfig)
  std::string policy;  // paper, orbit, hover, track
  uint64_t seed = 1;
  std::string out_dir;  // empty: headless
  // Called once before the mission flies, with its camera source and loop
  // options: a front end adds observers that draw the source's exposures
  // (the live web view) or sets the loop's stop / abort flags.
  std::function<void(SimCameraSource*, MissionLoopOptions*)> customize = nullptr;
  // Called once after `customize`: a source the mission reads instead of the
  // camera, wrapping it (SITL fault injection, eval/sitl_chaos.h). Null: the
  // camera itself.
  std::function<std::unique_ptr<FrameSource>(SimCameraSource*)> wrap_source = nullptr;
};

struct SimEpisodeMetrics {
  std::string policy;
  uint64_t seed = 0;
  double sim_seconds = 0;
  int64_t frames = 0;
  int captures = 0;
  int usable_captures = 0;
  int distinct_usable = 0;             // individuals with at least one usable capture
  double time_to_first_usable_s = -1;  // -1: none
  double min_distance_m = 1e9;         // closest 3-D approach to any animal
  int flight_responses = 0;
  int standoff_violations = 0;  // entries into < safety.min_standoff_m (truth)
  int geofence_violations = 0;  // exits beyond safety.geofence_radius_m
  double distance_flown_m = 0;
  int64_t safety_frames = 0;  // frames where the limiter changed the command
  double wall_seconds = 0;
  double cpu_seconds = 0;  // this thread's CPU time (immune to a busy machine)
  // Re-identification (issue 13): individuals with a usable left / right
  // flank / both, and the animal-position error of every capture (m).
  int usable_left = 0, usable_right = 0, both_flanks_usable = 0;
  std::vector<double> position_errors_m;
  // Herd coverage (run/truth_observer.h TruthTally).
  int herd_size = 0;
  double time_to_half_herd_s = -1, time_to_whole_herd_s = -1;
  int backoffs = 0;
  // Herd roster: its individuals at the end (merged entries not counted;
  // -1 without a roster), and the appearance check's questions and merges.
  int roster_individuals = -1;
  int appearance_questions = 0, appearance_verdicts = 0;
  double appearance_worker_s = 0, appearance_max_question_ms = 0;  // the matcher's thread
  // Entries merged into another by the end, and of those the ones whose
  // captures show another true animal than the entry they joined.
  int appearance_merges = 0, appearance_wrong_merges = 0;
};

struct SimEpisodeResult {
  SimEpisodeMetrics metrics;
  std::vector<SimCapture> captures;
  MissionResult mission;  // what the mission loop reports (commands, flags, latency)
};

using ControllerFactory = std::function<std::unique_ptr<Controller>()>;

// Flies one episode in process (LocalPlant). `make` overrides
// MakeController(spec.policy, ...) (tests). Throws doac::Error for a bad
// configuration or unwritable outputs.
SimEpisodeResult RunSimEpisode(const SimEpisodeSpec& spec, const ControllerFactory& make = {});

// Flies one episode over `plant` (in process or SITL) through the mission
// loop, with the simulated camera and the ground-truth observer; capture
// records name `source`. What RunSimEpisode and RunSitlMission share.
SimEpisodeResult FlySimEpisode(const SimEpisodeSpec& spec, SimPlant* plant,
                               const std::string& source, const ControllerFactory& make);

}  // namespace doac

#endif  // DOAC_EVAL_SIM_MISSION_H_
