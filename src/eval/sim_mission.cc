#include "eval/sim_mission.h"

#include <chrono>
#include <ctime>
#include <map>

#include "core/config_schema.h"
#include "core/error.h"
#include "run/mission_loop.h"
#include "run/sim_source.h"
#include "run/truth_observer.h"
#include "sim/perception_model.h"
#include "sim/scenario.h"
#include "sim/usable.h"

namespace doac {
namespace {

// Horizontal field of view of the simulated camera unless configured.
constexpr double kSimDefaultHfovDeg = 30.0;

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

Json SimMissionConfig(const Json& base, const Json& scenario,
                      const std::vector<std::string>& overrides) {
  // The simulated drone carries a zoom camera by default: at 69 degrees a
  // side-on zebra fills 500 px only within 8 m, inside any safe standoff
  // (docs/simulator.md). A config or --set that names the lens wins.
  Json cfg = Json{{"camera", {{"hfov_deg", kSimDefaultHfovDeg}}}};
  MergeConfig(&cfg, base.is_object() ? base : Json::object());
  MergeConfig(&cfg, scenario);
  for (const std::string& o : overrides) {
    Json layer = Json::object();  // a misspelt or moved key is refused, not ignored
    ApplyOverride(&layer, o);
    CheckConfigLayer(layer, "--set " + o);
    ApplyOverride(&cfg, o);
  }
  return cfg;
}

SimEpisodeResult FlySimEpisode(const SimEpisodeSpec& spec, SimPlant* plant,
                               const std::string& source, const ControllerFactory& make) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuSeconds();
  const Json& cfg = spec.config;
  const sim::SimSettings settings = sim::SimSettingsFromConfig(cfg);

  // The controller sees the paper's unitless commands scaled to SI here.
  Json ccfg = cfg;
  ccfg["mission"]["paper"]["yaw_scale"] = settings.paper_yaw_scale;
  ccfg["mission"]["paper"]["forward_scale"] = settings.paper_forward_scale;
  if (!ccfg["mission"].contains("class_names")) {
    // The simulated detector's classes (sim/world.h built-in species ids).
    ccfg["mission"]["class_names"] = {"zebra", "giraffe", "onager", "wild_dog", "gazelle"};
  }
  const ControllerFactory factory =
      make ? make : ControllerFactory([&] { return MakeController(spec.policy, ccfg); });

  SimSourceConfig sc;
  sc.fps = settings.fps;
  sc.duration_s = settings.duration_s;
  sc.camera = CameraFromConfig(cfg);
  sc.perception = sim::PerceptionModelFromConfig(cfg);
  sc.class_names = ccfg["mission"]["class_names"].get<std::vector<std::string>>();
  // The appearance check (mission.appearance) needs pixels: ImageOf then
  // renders the frames it asks about, and the crops of captures.
  AppearanceServiceConfig ac;
  ac.check = AppearanceConfigFromConfig(ccfg);
  ac.sim_latency_s = settings.appearance_latency_s;
  std::unique_ptr<AppearanceService> appearance;
  if (ac.check.enabled) appearance = std::make_unique<AppearanceService>(ac);
  const bool draw = !spec.out_dir.empty() || appearance;
  const double t_start = plant->world().t();  // SITL's hand-over took some sim time
  SimCameraSource camera(plant, sc, spec.seed, draw);

  MissionLoopOptions lo;
  lo.make_controller = factory;
  lo.vehicle = &plant->vehicle();
  lo.command_path = CommandPathFromConfig(ccfg);
  // The paper's policy ends at its first capture: the drone then hovers for
  // the rest of the flight, so every policy is judged per minute of the same
  // mission time.
  lo.when_done = settings.restart_when_done ? WhenDone::kRestart : WhenDone::kHover;
  lo.out_dir = spec.out_dir;
  lo.appearance = appearance.get();
  lo.capture.source = source;
  lo.capture.config_digest = ConfigDigest(cfg);
  lo.capture.reid = ReidContextFromConfig(cfg, "", "doac-sim-perception");
  lo.capture.reid.wall_clock = true;
  TruthConfig tc;
  tc.usable = sim::UsableFromConfig(cfg);
  tc.min_standoff_m = lo.command_path.safety.min_standoff_m;
  tc.geofence_radius_m = lo.command_path.safety.geofence_radius_m;
  tc.out_dir = spec.out_dir;
  GroundTruthObserver truth(&camera, tc);
  lo.observers.push_back(&truth);
  if (spec.customize) spec.customize(&camera, &lo);
  std::unique_ptr<FrameSource> wrapped = spec.wrap_source ? spec.wrap_source(&camera) : nullptr;
  const MissionResult mr = RunMission(wrapped ? wrapped.get() : &camera, lo);

  SimEpisodeResult res;
  SimEpisodeMetrics& m = res.metrics;
  const TruthTally& t = truth.tally();
  m.policy = spec.policy;
  m.seed = spec.seed;
  m.sim_seconds = plant->world().t() - t_start;
  m.frames = mr.ticks;
  m.captures = t.captures;
  m.usable_captures = t.usable_captures;
  m.distinct_usable = t.distinct_usable;
  m.time_to_first_usable_s = t.time_to_first_usable_s;
  m.min_distance_m = t.min_distance_m;
  m.standoff_violations = t.standoff_violations;
  m.geofence_violations = t.geofence_violations;
  m.usable_left = t.usable_left;
  m.usable_right = t.usable_right;
  m.both_flanks_usable = t.both_flanks_usable;
  m.position_errors_m = t.position_errors_m;
  m.herd_size = static_cast<int>(plant->world().animals().size());
  m.time_to_half_herd_s = t.time_to_half_herd_s;
  m.time_to_whole_herd_s = t.time_to_whole_herd_s;
  m.backoffs = t.backoffs;
  m.flight_responses = plant->world().flight_responses();
  m.distance_flown_m = plant->world().drone().distance_flown_m;
  m.safety_frames = mr.limited_ticks;
  if (mr.roster.is_object() && mr.roster.contains("individuals")) {
    m.roster_individuals = 0;
    for (const Json& r : mr.roster["individuals"])
      m.roster_individuals += !r.contains("merged_into");
  }
  if (mr.roster.is_object() && mr.roster.contains("individuals")) {
    // The truth of every merge: the animal most captures of each entry show.
    std::map<int, std::map<int, int>> seen;  // roster id -> true animal -> captures
    const std::vector<SimCapture>& tc = truth.captures();
    for (size_t i = 0; i < mr.captures.size() && i < tc.size(); ++i) {
      if (tc[i].animal_id >= 0) ++seen[mr.captures[i].decision.individual][tc[i].animal_id];
    }
    auto animal = [&](int id) {
      int best = -1, n = 0;
      for (const auto& [a, k] : seen[id]) {
        if (k > n) best = a, n = k;
      }
      return best;
    };
    for (const Json& r : mr.roster["individuals"]) {
      if (!r.contains("merged_into")) continue;
      ++m.appearance_merges;
      const int a = animal(r["id"].get<int>()), b = animal(r["merged_into"].get<int>());
      if (a >= 0 && b >= 0 && a != b) ++m.appearance_wrong_merges;
    }
  }
  if (appearance) {
    const AppearanceStats st = appearance->stats();
    m.appearance_questions = st.asked;
    m.appearance_verdicts = static_cast<int>(mr.appearance_verdicts);
    m.appearance_worker_s = st.worker_ms / 1000.0;
    m.appearance_max_question_ms = st.max_query_ms;
  }
  res.captures = truth.captures();
  res.mission = mr;
  m.cpu_seconds = ThreadCpuSeconds() - cpu0;
  m.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

SimEpisodeResult RunSimEpisode(const SimEpisodeSpec& spec, const ControllerFactory& make) {
  LocalPlant plant(sim::WorldConfigFromConfig(spec.config), spec.seed);
  return FlySimEpisode(spec, &plant, "sim:seed" + std::to_string(spec.seed), make);
}

}  // namespace doac
