// `doac sim-vehicle`: the simulator as a MAVLink autopilot, so ground-control
// software, scripts or `doac fly` can fly it over UDP.
//
//   doac sim-vehicle --mavlink udp://:14540                # listen (doac fly --vehicle
//                                                          #   mavlink:udp://127.0.0.1:14540)
//   doac sim-vehicle --mavlink udp://127.0.0.1:14550       # talk to QGroundControl
//   doac sim-vehicle --arsdk :44444                         # a Parrot Anafi (doac fly
//                                                          #   --vehicle anafi:127.0.0.1)
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "apps/doac/command.h"
#include "apps/doac/config_flags.h"
#include "arsdk/net.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "eval/sim_mission.h"
#include "sim/scenario.h"
#include "sim/world.h"
#include "simlink/sim_anafi.h"
#include "simlink/sim_autopilot.h"

namespace doac::app {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

struct Args {
  std::string url;
  std::string arsdk;  // HOST:PORT of the discovery port (an Anafi)
  int c2d_port = 0;
  std::string scenario = "herd";
  std::string config;
  std::vector<std::string> sets;
  std::string autopilot = "px4";
  uint64_t seed = 1;
  double telemetry_hz = 20;
  double duration_s = 0;  // 0: until SIGINT / SIGTERM
  bool on_ground = false;
};

// The world the simulated vehicle flies: scenario, configuration, overrides.
sim::WorldConfig WorldFromArgs(const Args& a) {
  Json base = a.config.empty() ? Json::object() : LoadConfigFile(a.config);
  const Json cfg = SimMissionConfig(base, sim::LoadScenario(a.scenario), a.sets);
  return sim::WorldConfigFromConfig(cfg);
}

// Runs `drone` (SimAutopilot or SimAnafi) against the wall clock until
// SIGINT / SIGTERM or --duration seconds of its time.
template <class Drone>
void Serve(Drone& drone, const sim::World& world, double duration_s) {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::thread timer;
  if (duration_s > 0) {
    timer = std::thread([&] {
      const double end = world.t() + duration_s;
      while (!g_stop && drone.now() < end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      g_stop = true;
    });
  }
  drone.Run(g_stop, 50);
  if (timer.joinable()) timer.join();
}

// The simulator as a Parrot Anafi over ARSDK.
void RunArsdk(const Args& a) {
  const arsdk::HostPort hp = arsdk::ParseHostPort(a.arsdk, 44444, "--arsdk " + a.arsdk);
  if (a.c2d_port < 0 || a.c2d_port > 65535) throw Error("--c2d-port: must be 0..65535");
  sim::World world(WorldFromArgs(a), a.seed);
  SimAnafiConfig sc;
  sc.bind_host = hp.host;
  sc.discovery_port = hp.port;
  sc.c2d_port = a.c2d_port;
  sc.start_on_ground = a.on_ground;
  SimAnafi drone(&world, sc);
  std::fprintf(stderr,
               "sim-vehicle: ARSDK drone (Anafi), scenario %s, %zu animals, discovery port %d, "
               "c2d port %d\n",
               a.scenario.c_str(), world.animals().size(), drone.discovery_port(),
               drone.c2d_port());
  Serve(drone, world, a.duration_s);
  const arsdk::EndpointStats ls = drone.link_stats();
  std::fprintf(stderr,
               "sim-vehicle: %.1f s, %llu PCMD, %d photos, state %s, unknown commands %llu, "
               "events acked %llu, given up %llu\n",
               world.t(), static_cast<unsigned long long>(drone.pcmd_received()), drone.photos(),
               arsdk::FlyingStateName(drone.flying_state()),
               static_cast<unsigned long long>(ls.unknown_commands),
               static_cast<unsigned long long>(ls.acks_in),
               static_cast<unsigned long long>(ls.given_up));
}

void Run(const Args& a) {
  if (!a.arsdk.empty()) return RunArsdk(a);
  if (a.url.rfind("udp://", 0) != 0) {
    throw Error("--mavlink " + a.url + ": expected udp://HOST:PORT or udp://:PORT");
  }
  sim::World world(WorldFromArgs(a), a.seed);
  SimAutopilotConfig apc;
  apc.flavour = CheckFlavour(a.autopilot);
  apc.telemetry_hz = a.telemetry_hz;
  apc.start_on_ground = a.on_ground;
  SimAutopilot ap(&world, a.url, apc);
  std::fprintf(stderr, "sim-vehicle: %s autopilot, scenario %s, %zu animals, UDP port %d\n",
               a.autopilot.c_str(), a.scenario.c_str(), world.animals().size(), ap.port());
  Serve(ap, world, a.duration_s);
  std::fprintf(stderr, "sim-vehicle: %.1f s, %llu setpoints, %d camera triggers, mode %s\n",
               world.t(), static_cast<unsigned long long>(ap.setpoints_received()),
               ap.camera_triggers(), ap.mode().c_str());
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "sim-vehicle", "Run the simulator as a MAVLink vehicle over UDP, or as an ARSDK Anafi");
  auto* mav = sub->add_option("--mavlink", a->url,
                              "udp://:PORT (listen) or udp://HOST:PORT (send to a GCS)");
  auto* ars = sub->add_option("--arsdk", a->arsdk,
                              "HOST:PORT: answer ARSDK discovery there, as an Anafi (:44444)");
  mav->excludes(ars);
  sub->add_option("--c2d-port", a->c2d_port, "with --arsdk: UDP port for commands (0: any free)")
      ->capture_default_str()
      ->check(Within(0, 65535));
  sub->add_option("--scenario", a->scenario, "built-in scenario or a YAML file")
      ->capture_default_str();
  AddConfigFlags(sub, &a->config, &a->sets);
  sub->add_option("--autopilot", a->autopilot, "px4 or ardupilot conventions")
      ->capture_default_str();
  sub->add_option("--seed", a->seed, "world seed")->capture_default_str()->check(Within(0, 1.8e19));
  sub->add_option("--telemetry-hz", a->telemetry_hz, "telemetry rate, 10..50")
      ->capture_default_str()
      ->check(Within(10, 50));
  sub->add_option("--duration", a->duration_s, "stop after this many seconds (0: run until ^C)")
      ->check(Within(0, 1e7));
  sub->add_flag("--on-ground", a->on_ground, "start landed and disarmed (default: hovering)");
  sub->callback([a] {
    if (a->url.empty() && a->arsdk.empty()) throw Error("sim-vehicle: give --mavlink or --arsdk");
    Run(*a);
  });
}

}  // namespace
DOAC_COMMAND(sim_vehicle, Setup);
}  // namespace doac::app
