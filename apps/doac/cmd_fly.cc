// `doac fly`: the live mission. Video in, commands out, every command
// through the safety layer; SIGINT / SIGTERM hover and close the logs.
//
//   doac fly --vehicle mavlink:udp://:14540 --video rtsp://192.168.53.1/live
//            --detector yolo11n.torchscript --pose pose.pt --config field.yaml
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "apps/doac/config_flags.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "perception/cli_options.h"
#include "perception/pipeline.h"
#include "run/command_path.h"
#include "run/fly.h"
#include "ui/mission_view.h"
#include "vehicle/takeoff.h"
#include "vehicle/wildbridge_vehicle.h"
#include "wildbridge/guardian.h"

namespace doac::app {
namespace cmd_fly {

std::atomic<bool> g_stop{false};
std::atomic<bool> g_abort{false};
void OnStop(int) { g_stop = true; }
std::atomic<bool> g_reengage{false};
void OnAbort(int) { g_abort = !g_abort; }    // SIGUSR1 toggles operator abort (hover, pause)
void OnReengage(int) { g_reengage = true; }  // SIGUSR2: re-engage after a pilot takeover

struct Args {
  FlyOptions fly;
  std::string config;
  std::vector<std::string> sets;
  bool quiet = false;
  std::string ui, gcs;  // the live view and the ground station (ui/mission_view.h)
  bool no_predict = false;
};

void Run(Args a) {
  Json cfg = a.config.empty() ? Json::object() : LoadConfigFile(a.config);
  for (const auto& s : a.sets) ApplyOverride(&cfg, s);
  a.fly.config = cfg;
  // Before the output folder or the live view exist (RunFly checks it too).
  if (a.fly.takeoff_alt_m) {
    CheckTakeoffAltitude(*a.fly.takeoff_alt_m, CommandPathFromConfig(cfg).safety);
  }
  a.fly.pipelined = PipelineFor(a.fly.perception).split_stages;
  a.fly.predict = !a.no_predict;
  a.fly.status_line = !a.quiet && ::isatty(STDERR_FILENO);
  a.fly.stop = &g_stop;
  a.fly.abort = &g_abort;
  a.fly.reengage = &g_reengage;
  std::signal(SIGINT, OnStop);
  std::signal(SIGTERM, OnStop);
  std::signal(SIGUSR1, OnAbort);
  std::signal(SIGUSR2, OnReengage);
  // The page's HOLD is the same operator abort as SIGUSR1.
  ui::OperatorViewOptions vo;
  vo.ui = a.ui;
  vo.gcs = a.gcs;
  vo.track_csv = a.fly.out_dir + "/track.csv";
  vo.hold = &g_abort;
  std::error_code ec;
  const bool had_out = std::filesystem::exists(a.fly.out_dir, ec);
  MakeDirs(a.fly.out_dir);
  ui::OperatorView view(vo);
  if (!view.url().empty()) {
    std::fprintf(stderr, "doac ui: %s\n", view.url().c_str());
    std::fflush(stderr);
  }
  a.fly.customize = [&view](Vehicle*, MissionLoopOptions* lo) { view.Attach(lo); };
  // WildBridge never times out a stick: a guardian process zeroes them when
  // this one ends, however it ends (wildbridge/guardian.h).
  std::unique_ptr<wildbridge::GuardianProcess> guardian;
  if (a.fly.vehicle_url.rfind("wildbridge:", 0) == 0) {
    const WildbridgeVehicleConfig wc = WildbridgeVehicleFromConfig(cfg);
    const wildbridge::Address app = ResolveWildbridgeUrl(a.fly.vehicle_url, wc);
    a.fly.vehicle_url = "wildbridge:" + app.host + ":" + std::to_string(app.port);
    std::vector<std::string> argv = {
        "/proc/self/exe", "wildbridge-guardian",
        "--host",         app.host,
        "--port",         std::to_string(app.port),
        "--action",       wildbridge::SafeActionName(wc.guardian_action),
        "--timeout",      std::to_string(wc.http_timeout_s)};
    if (!wc.safety_token.empty()) {
      argv.push_back("--token");
      argv.push_back(wc.safety_token);
    }
    guardian = std::make_unique<wildbridge::GuardianProcess>(argv);
  }
  FlySummary s;
  try {
    s = RunFly(a.fly);
  } catch (...) {
    if (guardian) guardian->Release();  // doac's own end: the vehicle left the sticks at zero
    // A start that failed (no vehicle, bad input) leaves no folder of its own behind;
    // remove() takes it only while it is empty.
    if (!had_out) std::filesystem::remove(a.fly.out_dir, ec);
    throw;
  }
  if (guardian) guardian->Release();
  std::printf("fly: %s after %.1f s: %lld frames in, %lld processed, %lld dropped, %d captures\n",
              s.end_reason.c_str(), s.seconds, static_cast<long long>(s.frames_in),
              static_cast<long long>(s.frames_processed), static_cast<long long>(s.frames_dropped),
              s.captures);
  std::printf(
      "fly: frame-to-command latency p50 %.1f ms, p99 %.1f ms (budget %.0f ms, %.0f %% "
      "over); perception p50 %.1f ms\n",
      s.latency_p50_ms, s.latency_p99_ms, a.fly.budget_ms, 100 * s.over_budget_frac,
      s.perception_p50_ms);
  std::printf(
      "fly: %.1f decisions/s (%lld predicted), perception age p50 %.1f ms, p99 %.1f ms; "
      "perception %s, %lld frames late\n",
      s.decisions_per_s, static_cast<long long>(s.predicted_decisions), s.perception_age_p50_ms,
      s.perception_age_p99_ms, s.perception.c_str(), static_cast<long long>(s.frames_late));
  if (!s.watchdogs.empty()) std::printf("fly: safety layer acted: %s\n", s.watchdogs.c_str());
  if (!s.failsafe.empty()) std::printf("fly: failsafe: %s\n", s.failsafe.c_str());
  std::printf("fly: logs in %s\n", a.fly.out_dir.c_str());
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("fly", "Fly a live mission: video in, MAVLink/sim commands out");
  sub->add_option("--vehicle", a->fly.vehicle_url,
                  "sim | mavlink:udp://HOST:PORT | mavlink:udp://:PORT | anafi:HOST[:PORT] | "
                  "wildbridge:HOST[:PORT] | wildbridge:auto")
      ->required();
  sub->add_option("--video", a->fly.video, "rtsp://..., camera index, or a video file")->required();
  AddPerceptionFlags(sub, &a->fly.perception, /*require_detector=*/true);
  AddConfigFlags(sub, &a->config, &a->sets);
  sub->add_option("--profile", a->fly.profile, "mission profile: orbit or paper")
      ->capture_default_str();
  sub->add_option("--out", a->fly.out_dir, "output folder")->capture_default_str();
  sub->add_option("--rate", a->fly.control_hz, "control rate (Hz)")->capture_default_str();
  // Given at all, it must be a take-off altitude: 0 is refused, not "off".
  auto takeoff = std::make_shared<double>(0);
  auto* takeoff_opt = sub->add_option("--takeoff", *takeoff,
                                      "arm, take control and climb to this altitude (m) first");
  sub->add_option("--max-seconds", a->fly.max_seconds, "stop after this long (0: no limit)")
      ->check(Within(0, 1e7));
  sub->add_flag("--no-predict", a->no_predict,
                "hold the last command between perceived frames (default: decide on the "
                "tracker's predicted boxes every tick)");
  sub->add_flag("--quiet", a->quiet, "no live status line");
  sub->add_option("--ui", a->ui,
                  "serve the live view at [HOST:]PORT (loopback unless a host is given; the "
                  "URL with its access token is printed)");
  sub->add_option("--gcs", a->gcs,
                  "send STATUSTEXT and CAMERA_IMAGE_CAPTURED to a ground station, "
                  "udp://HOST:PORT");
  sub->callback([a, takeoff, takeoff_opt] {
    if (takeoff_opt->count() > 0) a->fly.takeoff_alt_m = *takeoff;
    Run(*a);
  });
}

}  // namespace cmd_fly
DOAC_COMMAND(fly, cmd_fly::Setup);
}  // namespace doac::app
