// `doac sim`: fly missions in the closed-loop simulator. With no flags it
// flies one `orbit` mission over the `herd` scenario and writes captures,
// events.csv, trajectory.png and report.md/html into out/sim.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "apps/doac/config_flags.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "eval/arsdk_mission.h"
#include "eval/montecarlo.h"
#include "eval/reid_sim.h"
#include "eval/report.h"
#include "eval/sim_mission.h"
#include "eval/sitl.h"
#include "eval/sitl_chaos.h"
#include "eval/wildbridge_mission.h"
#include "sim/scenario.h"
#include "ui/mission_view.h"

namespace doac::app {
namespace cmd_sim {

const std::vector<std::string> kPolicies = {"hover", "track", "paper", "orbit"};

struct SimArgs {
  std::string scenario = "herd";
  std::string policy = "orbit";
  int episodes = 1;
  uint64_t seed = 1;
  std::vector<std::string> sets;
  std::string config;
  std::string out = "out/sim";
  bool json = false;
  int jobs = 1;
  bool compare = false;
  double duration = -1;
  std::string link = "inproc";
  bool no_outputs = false;
  std::string ui;    // --ui [HOST:]PORT: watch the mission live
  std::string gcs;   // --gcs udp://HOST:PORT: STATUSTEXT etc. to a ground station
  double speed = 0;  // --speed: times real time (default 1 with --ui)

  // --chaos SEED: a chaos flight over MAVLink or ARSDK (eval/sitl_chaos.h); -1: none.
  int64_t chaos = -1;
  bool reid = false;               // --reid: identify the captures against another mission's
  int64_t reid_gallery_seed = -1;  // its seed (default: --seed + 1000)
  bool reid_sweep = false;         // --reid-sweep: the flank-angle / box-size study
};

std::atomic<bool> g_stop{false};
void OnStop(int) { g_stop = true; }

// The mission a person watches: one episode, paced, with the live view and
// the ground station when asked; every shown episode writes track.csv.
SimEpisodeResult FlyShown(const SimArgs& a, SimEpisodeSpec spec,
                          const std::function<SimEpisodeResult(const SimEpisodeSpec&)>& fly) {
  ui::OperatorViewOptions vo;
  vo.ui = a.ui;
  vo.gcs = a.gcs;
  vo.speed = a.speed > 0 ? a.speed : (a.ui.empty() ? 0 : 1);
  vo.track_csv = spec.out_dir + "/track.csv";
  MakeDirs(spec.out_dir);
  ui::OperatorView view(vo);
  if (!view.url().empty()) {
    std::fprintf(stderr, "doac ui: %s\n", view.url().c_str());
    std::fflush(stderr);
  }
  const bool watched = !a.ui.empty() || !a.gcs.empty() || a.speed > 0;
  spec.customize = [&](SimCameraSource* source, MissionLoopOptions* lo) {
    if (watched) lo->stop = &g_stop;
    view.Attach(lo, ui::SimExposurePainter(source, 960));
  };
  return fly(spec);
}

void Run(const SimArgs& a) {
  const bool wildbridge = a.link == "wildbridge";
  const bool mavlink = a.link == "mavlink", arsdk = a.link == "arsdk" || wildbridge;
  if (!mavlink && !arsdk && a.link != "inproc")
    throw Error("--link " + a.link + ": expected inproc, mavlink, arsdk or wildbridge");
  // A chaos flight injects into a simulated drone behind a real link: the
  // PX4 / ArduPilot autopilot over MAVLink or the Anafi over ARSDK.
  if (a.chaos >= 0 && a.link != "mavlink" && a.link != "arsdk") {
    throw Error("--chaos: needs --link mavlink or --link arsdk (--link " + a.link +
                " has no fault hooks)");
  }
  // Over a real link (MAVLink, ARSDK as a Parrot Anafi, WildBridge as a DJI
  // drone): one episode at a time.
  auto linked = [&](const SimEpisodeSpec& spec) {
    if (wildbridge) return RunWildbridgeMission(spec);
    return arsdk ? RunArsdkMission(spec) : RunSitlMission(spec);
  };
  auto fly = [&](const SimEpisodeSpec& spec) {
    return mavlink || arsdk ? linked(spec) : RunSimEpisode(spec);
  };
  if (a.episodes < 1) throw Error("--episodes: must be >= 1");
  if (!a.compare && std::find(kPolicies.begin(), kPolicies.end(), a.policy) == kPolicies.end()) {
    throw Error("--policy " + a.policy +
                ": unknown policy (expected hover, track, paper or orbit)");
  }
  if (a.jobs < 1) throw Error("--jobs: must be >= 1");
  if (!a.no_outputs) {
    const int stale = RemoveStaleTemps(a.out);  // left by a sim that died mid-write
    if (stale > 0) {
      std::fprintf(stderr, "--out %s: removed %d temp files left by processes that died\n",
                   a.out.c_str(), stale);
    }
  }
  const Json base = a.config.empty() ? Json::object() : LoadConfigFile(a.config);
  std::vector<std::string> sets = a.sets;
  if (a.duration > 0)
    sets.push_back("sim.duration_s=" + std::to_string(a.duration));
  else if (a.duration != -1)
    throw Error("--duration: must be > 0 seconds");
  const Json cfg = SimMissionConfig(base, sim::LoadScenario(a.scenario), sets);
  if (a.chaos >= 0) {  // one long flight over MAVLink or ARSDK with faults from the seed
    ChaosFlightOptions co;
    co.flight_s = a.duration > 0 ? a.duration : 3600;
    co.chaos.seed = static_cast<uint64_t>(a.chaos);
    co.chaos.link = mavlink ? ChaosLink::kMavlink : ChaosLink::kArsdk;
    co.out_dir = a.out;
    const ChaosFlightResult r = RunSitlChaosFlight(cfg, a.policy, a.seed, co);
    std::printf("%s", ChaosTable(r.summary).c_str());
    std::printf("summary: %s/chaos.json\n", a.out.c_str());
    if (!r.ok)
      throw Error("--chaos: a fault went unanswered or late, memory grew or a record broke");
    return;
  }
  std::vector<std::string> policies = a.compare ? kPolicies : std::vector<std::string>{a.policy};
  const bool watched = !a.ui.empty() || !a.gcs.empty() || a.speed > 0;
  if (a.speed < 0) throw Error("--speed: must be > 0 (times real time)");
  if (watched && (a.compare || a.episodes != 1 || a.no_outputs)) {
    throw Error("--ui/--gcs/--speed: watch one mission (no --compare, --episodes or --no-outputs)");
  }
  if (watched && a.reid) throw Error("--reid: not while watching a mission (--ui/--gcs/--speed)");
  if (watched) {
    std::signal(SIGINT, OnStop);
    std::signal(SIGTERM, OnStop);
    const auto t0 = std::chrono::steady_clock::now();
    const SimEpisodeResult r = FlyShown(a, {cfg, a.policy, a.seed, a.out}, fly);
    SimAggregate agg = Aggregate({r.metrics});
    agg.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    SimReportInput in;
    in.scenario = a.scenario;
    in.config_digest = ConfigDigest(cfg);
    in.seed = a.seed;
    in.rows = {agg};
    in.shown = &r;
    in.has_trajectory = true;
    WriteSimReport(a.out, in);
    std::printf("%s", CompareTable(in.rows).c_str());
    std::printf("report: %s/report.md\n", a.out.c_str());
    return;
  }

  if (a.reid && a.no_outputs) {
    throw Error("--reid: identifies the written captures (drop --no-outputs)");
  }
  // --reid: the gallery, one orbit mission over the same population (the
  // configuration's sim.population_seed) on another episode seed.
  std::unique_ptr<ReidGallery> gallery;
  uint64_t gallery_seed = 0;
  std::string reid_csv = ReidCsvHeader(), reid_summary;
  std::vector<ReidQuery> reid_pooled;
  std::vector<ReidCapture> gallery_photos;
  if (a.reid_sweep && !a.reid) throw Error("--reid-sweep: needs --reid (the gallery)");
  if (a.reid) {
    gallery_seed =
        a.reid_gallery_seed >= 0 ? static_cast<uint64_t>(a.reid_gallery_seed) : a.seed + 1000;
    const std::string dir = a.out + "/reid-gallery";
    // One animal at a time (the survey off): a gallery wants both flanks of
    // each individual it holds.
    Json gcfg = cfg;
    gcfg["mission"]["herd"]["enabled"] = false;
    const std::vector<ReidCapture> photos =
        GalleryCaptures(fly({gcfg, "orbit", gallery_seed, dir}));
    std::set<int> ids;
    for (const ReidCapture& c : photos) ids.insert(c.animal_id);
    gallery = std::make_unique<ReidGallery>(photos, IdentifyConfig{});
    gallery_photos = photos;
    reid_summary =
        "Gallery: the usable captures of one orbit mission (one animal at a time), seed " +
        std::to_string(gallery_seed) + " (" + dir + "): " + std::to_string(photos.size()) +
        " photos of " + std::to_string(ids.size()) +
        " individuals. Queries: every capture of an animal in each policy's flight, "
        "seed " +
        std::to_string(a.seed) + ".\n\n";
  }

  std::vector<SimAggregate> rows;
  std::vector<SimEpisodeResult> shown;
  for (const std::string& p : policies) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<SimEpisodeMetrics> eps;
    if (mavlink || arsdk) {
      // Every setpoint crosses a real UDP socket; one episode at a time.
      for (int i = 0; i < a.episodes; ++i) {
        eps.push_back(linked({cfg, p, a.seed + static_cast<uint64_t>(i), ""}).metrics);
      }
    } else {
      eps = RunMonteCarlo(cfg, p, a.seed, a.episodes, a.jobs);
    }
    SimAggregate agg = Aggregate(eps);
    agg.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rows.push_back(agg);
    if (!a.no_outputs) {
      // The first seed again, now drawing: identical physics, plus files.
      const std::string dir = a.compare ? a.out + "/" + p : a.out;
      shown.push_back(FlyShown(a, {cfg, p, a.seed, dir}, fly));
      if (gallery) {
        // The shown flight, and with --episodes N the other seeds flown
        // again with drawing, each identified against the gallery.
        std::vector<ReidMetrics> flights = {gallery->Evaluate(QueryCaptures(shown.back()))};
        for (int i = 1; i < a.episodes; ++i) {
          const uint64_t s = a.seed + static_cast<uint64_t>(i);
          const SimEpisodeResult r =
              fly({cfg, p, s, dir + "/reid-flights/seed-" + std::to_string(s)});
          flights.push_back(gallery->Evaluate(QueryCaptures(r)));
        }
        rows.back().reid = SummarizeReid(flights);
        for (const ReidMetrics& m : flights) {
          reid_csv += ReidCsvRows(p, m.rows);
          reid_pooled.insert(reid_pooled.end(), m.rows.begin(), m.rows.end());
        }
      }
    }
  }
  std::string sweep_md;
  if (gallery && a.reid_sweep) {
    const ReidMetrics m = gallery->Evaluate(
        SweepCaptures(cfg, a.seed, gallery_photos, ReidSweep{}, a.out + "/reid-sweep"));
    reid_csv += ReidCsvRows("sweep", m.rows);
    sweep_md =
        "\n## Controlled sweep (--reid-sweep)\n\nEvery individual and flank of the "
        "gallery photographed alone in the world of seed " +
        std::to_string(a.seed) +
        ", 32 degrees from above, at flank offsets and box sizes across the bins (" +
        std::to_string(m.queries) + " views, " + std::to_string(m.wrong_verified) +
        " verified wrong).\n\n" + ReidBinsMarkdown(m.rows);
  }
  if (gallery) {
    WriteFileAtomic(a.out + "/reid.csv", reid_csv);
    WriteFileAtomic(a.out + "/reid.md", "# doac sim --reid\n\n" + reid_summary +
                                            CompareMarkdown(rows) +
                                            "\n## By flank offset and box size (all policies)\n\n" +
                                            ReidBinsMarkdown(reid_pooled) + sweep_md);
  }
  if (!a.no_outputs) {
    SimReportInput in;
    in.scenario = a.scenario;
    in.config_digest = ConfigDigest(cfg);
    in.seed = a.seed;
    in.rows = rows;
    in.shown = &shown.back();
    in.has_trajectory = !a.compare;
    WriteSimReport(a.out, in);
  }
  if (a.json) {
    if (a.compare) {
      Json j = Json::object();
      for (const auto& r : rows) j[r.policy] = AggregateJson(r);
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("%s\n", AggregateJson(rows.front()).dump().c_str());
    }
    return;
  }
  std::printf("scenario %s, %d episode(s) from seed %llu, %.0f s each\n", a.scenario.c_str(),
              a.episodes, static_cast<unsigned long long>(a.seed),
              rows.front().sim_seconds / std::max(1, rows.front().episodes));
  std::printf("%s", CompareTable(rows).c_str());
  for (const auto& r : rows) {
    std::printf("%s: %.0f s simulated in %.2f s wall (%.0fx real time per core)\n",
                r.policy.c_str(), r.sim_seconds, r.wall_seconds, r.speedup());
  }
  if (gallery) std::printf("re-ID: %s/reid.md, %s/reid.csv\n", a.out.c_str(), a.out.c_str());
  if (!a.no_outputs) std::printf("report: %s/report.md\n", a.out.c_str());
}

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "sim",
      "Fly missions in the closed-loop simulator (ground truth for re-ID usability);\n"
      "writes captures, events.csv, trajectory.png and report.md/html under --out");
  auto a = std::make_shared<SimArgs>();
  sub->add_option("--scenario", a->scenario,
                  "single, herd, skittish, bush, giraffe, or a YAML scenario file")
      ->capture_default_str();
  sub->add_option("--policy", a->policy, "hover, track, paper or orbit")->capture_default_str();
  sub->add_option("--episodes", a->episodes, "Monte Carlo episodes (seeds seed..seed+N-1)")
      ->capture_default_str()
      ->check(Within(1, 1e6));  // eval/montecarlo.h kMaxEpisodes
  sub->add_option("--seed", a->seed, "first seed")->capture_default_str()->check(Within(0, 1.8e19));
  AddConfigFlags(sub, &a->config, &a->sets);
  sub->add_option("--out", a->out, "output folder")->capture_default_str();
  sub->add_flag("--json", a->json, "print the aggregate metrics as one JSON object");
  sub->add_option("--jobs", a->jobs, "worker threads for Monte Carlo")
      ->capture_default_str()
      ->check(Within(1, 1024));
  sub->add_flag("--compare", a->compare, "run hover, track, paper and orbit on the same seeds");
  sub->add_option("--duration", a->duration, "flight seconds per episode (sim.duration_s)")
      ->check(Within(0.001, 86400));
  sub->add_option(
         "--link", a->link,
         "inproc (default), mavlink, arsdk (as a Parrot Anafi) or wildbridge (as a DJI drone "
         "through the WildBridge app)")
      ->capture_default_str();
  sub->add_flag("--no-outputs", a->no_outputs, "headless: metrics only, no files");
  sub->add_option("--ui", a->ui,
                  "watch the mission live in a browser at [HOST:]PORT (loopback unless a host "
                  "is given; the URL with its access token is printed)");
  sub->add_option("--gcs", a->gcs,
                  "send STATUSTEXT and CAMERA_IMAGE_CAPTURED to a ground station, "
                  "udp://HOST:PORT (QGroundControl: udp://127.0.0.1:14550)");
  sub->add_option("--speed", a->speed,
                  "fly at this many times real time (default 1 with --ui; otherwise as fast as "
                  "possible)");
  sub->add_option("--chaos", a->chaos,
                  "with --link mavlink or arsdk: one flight of --duration (default 3600) s with "
                  "faults injected at random from SEED; prints the answers against their bounds "
                  "and writes chaos.json under --out")
      ->check(Within(0, 9.2e18));
  sub->add_flag("--reid", a->reid,
                "measure re-identification: a gallery from an orbit mission (one animal at a "
                "time) over the same population (seed --seed + 1000, written to "
                "OUT/reid-gallery), each policy's captures identified against it (with "
                "--episodes N: N drawn flights per policy); reid_* columns, reid.md, reid.csv");
  sub->add_option("--reid-gallery-seed", a->reid_gallery_seed,
                  "episode seed of the --reid gallery mission (default --seed + 1000)")
      ->check(Within(0, 1.8e19));
  sub->add_flag("--reid-sweep", a->reid_sweep,
                "with --reid: also photograph every gallery individual across flank offsets "
                "(7.5 degree bins to 60) and box sizes (100 px bins, 200-900) and identify "
                "those views (reid.md, OUT/reid-sweep)");
  sub->callback([a] { Run(*a); });
}

}  // namespace cmd_sim

DOAC_COMMAND(sim, cmd_sim::Setup);

}  // namespace doac::app
