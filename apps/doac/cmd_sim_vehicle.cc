// `doac sim-vehicle`: the simulator as a MAVLink autopilot, so ground-control
// software, scripts or `doac fly` can fly it over UDP.
//
//   doac sim-vehicle --mavlink udp://:14540                # listen (doac fly --vehicle
//                                                          #   mavlink:udp://127.0.0.1:14540)
//   doac sim-vehicle --mavlink udp://127.0.0.1:14550       # talk to QGroundControl
//   doac sim-vehicle --arsdk :44444                         # a Parrot Anafi (doac fly
//                                                          #   --vehicle anafi:127.0.0.1)
//   doac sim-vehicle --wildbridge 127.0.0.1:8080           # a DJI drone through the WildBridge
//                                                          #   app (doac fly --vehicle
//                                                          #   wildbridge:127.0.0.1)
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
#include "simlink/sim_wildbridge.h"
#include "wildbridge/net.h"

namespace doac::app {
namespace cmd_sim_vehicle {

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
  std::string wildbridge;  // HOST:PORT of the app's HTTP port
  int telemetry_port = 8081;
  int discovery_port = 30000;
  std::string app_build = "may2026";
  std::string drone_name = "drone_1";
  std::string stick_log;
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

// The simulator as the WildBridge app on a DJI remote controller.
void RunWildbridge(const Args& a) {
  const wildbridge::Address hp =
      wildbridge::ParseAddress(a.wildbridge, 8080, "--wildbridge " + a.wildbridge);
  SimWildbridgeConfig sc;
  if (!wildbridge::ParseAppBuild(a.app_build, &sc.build)) {
    throw Error("--app-build " + a.app_build + ": expected jan2026, may2026 or safety");
  }
  if (a.drone_name.empty() || a.drone_name.find_first_of("\"\\\n") != std::string::npos) {
    throw Error("--drone-name: must be non-empty, without quotes, backslashes or newlines");
  }
  sim::World world(WorldFromArgs(a), a.seed);
  sc.bind_host = hp.host == "0.0.0.0" ? "" : hp.host;
  sc.http_port = hp.port;
  sc.telemetry_port = a.telemetry_port;
  sc.discovery_port = a.discovery_port;
  sc.start_on_ground = a.on_ground;
  sc.drone_name = a.drone_name;
  sc.stick_log = a.stick_log;
  // The aircraft flies the stick scale doac's configuration gives it.
  Json base = a.config.empty() ? Json::object() : LoadConfigFile(a.config);
  for (const auto& s : a.sets) ApplyOverride(&base, s);
  const Json& v = GetSection(GetSection(base, "vehicle", ""), "wildbridge", "vehicle");
  sc.stick_scale.horizontal_mps =
      GetNumber(v, "stick_horizontal_mps", sc.stick_scale.horizontal_mps, "vehicle.wildbridge");
  sc.stick_scale.vertical_mps =
      GetNumber(v, "stick_vertical_mps", sc.stick_scale.vertical_mps, "vehicle.wildbridge");
  sc.stick_scale.yaw_rate_dps =
      GetNumber(v, "stick_yaw_rate_dps", sc.stick_scale.yaw_rate_dps, "vehicle.wildbridge");
  SimWildbridge app(&world, sc);
  std::fprintf(stderr,
               "sim-vehicle: WildBridge app (build %s), scenario %s, %zu animals, HTTP port %d, "
               "telemetry port %d, discovery port %d\n",
               wildbridge::AppBuildName(sc.build), a.scenario.c_str(), world.animals().size(),
               app.http_port(), app.telemetry_port(), app.discovery_port());
  std::fflush(stderr);
  Serve(app, world, a.duration_s);
  std::fprintf(stderr,
               "sim-vehicle: %.1f s, %llu requests, %llu sticks, %llu telemetry lines, mode %s\n",
               world.t(), static_cast<unsigned long long>(app.requests()),
               static_cast<unsigned long long>(app.sticks_received()),
               static_cast<unsigned long long>(app.lines_sent()), app.flight_mode().c_str());
}

void Run(const Args& a) {
  if (!a.wildbridge.empty()) return RunWildbridge(a);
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
      "sim-vehicle",
      "Run the simulator as a MAVLink vehicle over UDP, an ARSDK Anafi or a DJI drone "
      "through WildBridge");
  auto* mav = sub->add_option("--mavlink", a->url,
                              "udp://:PORT (listen) or udp://HOST:PORT (send to a GCS)");
  auto* ars = sub->add_option("--arsdk", a->arsdk,
                              "HOST:PORT: answer ARSDK discovery there, as an Anafi (:44444)");
  mav->excludes(ars);
  auto* wbo = sub->add_option("--wildbridge", a->wildbridge,
                              "HOST:PORT: serve the WildBridge app's HTTP there, as a DJI drone "
                              "(the app's 127.0.0.1:8080; port 0: any free)");
  wbo->excludes(mav);
  wbo->excludes(ars);
  sub->add_option("--telemetry-port", a->telemetry_port,
                  "with --wildbridge: TCP telemetry port (0: any free)")
      ->capture_default_str()
      ->check(Within(0, 65535));
  sub->add_option("--discovery-port", a->discovery_port,
                  "with --wildbridge: UDP discovery port (0: any free, -1: none)")
      ->capture_default_str()
      ->check(Within(-1, 65535));
  sub->add_option("--app-build", a->app_build,
                  "with --wildbridge: the app build to behave as: jan2026, may2026 or safety")
      ->capture_default_str();
  sub->add_option("--drone-name", a->drone_name, "with --wildbridge: the app's drone name")
      ->capture_default_str();
  sub->add_option("--stick-log", a->stick_log,
                  "with --wildbridge: write every virtual stick received (monotonic time, 4 "
                  "axes) to this file");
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
    if (a->url.empty() && a->arsdk.empty() && a->wildbridge.empty()) {
      throw Error("sim-vehicle: give --mavlink, --arsdk or --wildbridge");
    }
    Run(*a);
  });
}

}  // namespace cmd_sim_vehicle
DOAC_COMMAND(sim_vehicle, cmd_sim_vehicle::Setup);
}  // namespace doac::app
