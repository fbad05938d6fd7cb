// `doac sim-vehicle`: the simulator as a MAVLink autopilot, so ground-control
// software, scripts or `doac fly` can fly it over UDP.
//
//   doac sim-vehicle --mavlink udp://:14540                # listen (doac fly --vehicle
//                                                          #   mavlink:udp://127.0.0.1:14540)
//   doac sim-vehicle --mavlink udp://127.0.0.1:14550       # talk to QGroundControl
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "apps/doac/command.h"
#include "core/error.h"
#include "eval/sim_mission.h"
#include "sim/scenario.h"
#include "sim/world.h"
#include "simlink/sim_autopilot.h"

namespace doac::app {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

struct Args {
  std::string url;
  std::string scenario = "herd";
  std::string config;
  std::vector<std::string> sets;
  std::string autopilot = "px4";
  uint64_t seed = 1;
  double telemetry_hz = 20;
  double duration_s = 0;  // 0: until SIGINT / SIGTERM
  bool on_ground = false;
};

void Run(const Args& a) {
  if (a.url.rfind("udp://", 0) != 0) {
    throw Error("--mavlink " + a.url + ": expected udp://HOST:PORT or udp://:PORT");
  }
  Json base = a.config.empty() ? Json::object() : LoadConfigFile(a.config);
  const Json cfg = SimMissionConfig(base, sim::LoadScenario(a.scenario), a.sets);
  sim::World world(sim::WorldConfigFromConfig(cfg), a.seed);
  SimAutopilotConfig apc;
  apc.flavour = CheckFlavour(a.autopilot);
  apc.telemetry_hz = a.telemetry_hz;
  apc.start_on_ground = a.on_ground;
  SimAutopilot ap(&world, a.url, apc);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::fprintf(stderr, "sim-vehicle: %s autopilot, scenario %s, %zu animals, UDP port %d\n",
               a.autopilot.c_str(), a.scenario.c_str(), world.animals().size(), ap.port());
  std::thread timer;
  if (a.duration_s > 0) {
    timer = std::thread([&] {
      const double end = world.t() + a.duration_s;
      while (!g_stop && ap.now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      g_stop = true;
    });
  }
  ap.Run(g_stop, 50);
  if (timer.joinable()) timer.join();
  std::fprintf(stderr, "sim-vehicle: %.1f s, %llu setpoints, %d camera triggers, mode %s\n",
               world.t(), static_cast<unsigned long long>(ap.setpoints_received()),
               ap.camera_triggers(), ap.mode().c_str());
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("sim-vehicle", "Run the simulator as a MAVLink vehicle over UDP");
  sub->add_option("--mavlink", a->url, "udp://:PORT (listen) or udp://HOST:PORT (send to a GCS)")
      ->required();
  sub->add_option("--scenario", a->scenario, "built-in scenario or a YAML file")
      ->capture_default_str();
  sub->add_option("--config", a->config, "configuration file (YAML or JSON)");
  sub->add_option("--set", a->sets, "override a config key: key.path=value");
  sub->add_option("--autopilot", a->autopilot, "px4 or ardupilot conventions")
      ->capture_default_str();
  sub->add_option("--seed", a->seed, "world seed")->capture_default_str();
  sub->add_option("--telemetry-hz", a->telemetry_hz, "telemetry rate, 10..50")
      ->capture_default_str();
  sub->add_option("--duration", a->duration_s, "stop after this many seconds (0: run until ^C)");
  sub->add_flag("--on-ground", a->on_ground, "start landed and disarmed (default: hovering)");
  sub->callback([a] { Run(*a); });
}

}  // namespace
DOAC_COMMAND(sim_vehicle, Setup);
}  // namespace doac::app
