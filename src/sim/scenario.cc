#include "sim/scenario.h"

#include <filesystem>

#include "core/config_schema.h"
#include "core/error.h"

namespace doac::sim {
namespace {

Json Herd(const std::string& species, int count) {
  return Json::array({Json{{"species", species}, {"count", count}}});
}

}  // namespace

const std::vector<std::string>& BuiltinScenarioNames() {
  static const std::vector<std::string> names = {"single", "herd", "skittish", "bush", "giraffe"};
  return names;
}

Json LoadScenario(const std::string& name_or_path) {
  Json sim;
  if (name_or_path == "single") {
    sim = {{"herd", Herd("zebra", 1)}, {"herd_spread_m", 0.0}};
  } else if (name_or_path == "herd") {
    sim = {{"herd", Herd("zebra", 12)}, {"herd_spread_m", 15.0}};
  } else if (name_or_path == "skittish") {
    sim = {
        {"herd", Herd("zebra", 6)},
        {"herd_spread_m", 12.0},
        {"behaviour", {{"fid_scale", 1.6}, {"flee_scale", 3.0}, {"vigilance_rate_per_s", 0.06}}}};
  } else if (name_or_path == "bush") {
    sim = {{"herd", Herd("zebra", 5)},
           {"herd_spread_m", 15.0},
           {"bushes", 14},
           {"bush_spread_m", 20.0}};
  } else if (name_or_path == "giraffe") {
    sim = {{"herd", Herd("giraffe", 3)}, {"herd_spread_m", 15.0}};
  } else {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(name_or_path, ec)) {
      throw Error("--scenario " + name_or_path +
                  ": unknown scenario (expected single, herd, skittish, bush, giraffe or a "
                  "YAML file)");
    }
    Json j = LoadConfigFile(name_or_path);
    if (!j.contains("sim")) throw Error(name_or_path + ": a scenario file needs a sim: section");
    CheckConfigLayer(j, name_or_path);
    return j;
  }
  return Json{{"sim", sim}};
}

SimSettings SimSettingsFromConfig(const Json& config) {
  const Json& s = GetSection(config, "sim", "");
  SimSettings o;
  o.duration_s = GetNumber(s, "duration_s", o.duration_s, "sim");
  o.fps = GetNumber(s, "fps", o.fps, "sim");
  o.restart_when_done = GetBool(s, "restart_when_done", o.restart_when_done, "sim");
  o.paper_yaw_scale = GetNumber(s, "paper_yaw_scale", o.paper_yaw_scale, "sim");
  o.paper_forward_scale = GetNumber(s, "paper_forward_scale", o.paper_forward_scale, "sim");
  o.appearance_latency_s = GetNumber(s, "appearance_latency_s", o.appearance_latency_s, "sim");
  if (!(o.appearance_latency_s >= 0 && o.appearance_latency_s <= 3600))
    throw Error("sim.appearance_latency_s: must be in [0, 3600]");
  if (!(o.duration_s > 0 && o.duration_s <= 86400))
    throw Error("sim.duration_s: must be in (0, 86400]");
  if (!(o.fps >= 1 && o.fps <= 240)) throw Error("sim.fps: must be in [1, 240]");
  return o;
}

WorldConfig WorldConfigFromConfig(const Json& config) {
  const Json& s = GetSection(config, "sim", "");
  WorldConfig w;
  const Json& o = GetSection(s, "origin", "sim");
  w.origin.lat_deg = GetNumber(o, "lat_deg", w.origin.lat_deg, "sim.origin");
  w.origin.lon_deg = GetNumber(o, "lon_deg", w.origin.lon_deg, "sim.origin");
  w.origin.alt_m = GetNumber(o, "alt_m", w.origin.alt_m, "sim.origin");
  if (std::abs(w.origin.lat_deg) > 85) throw Error("sim.origin.lat_deg: must be within +-85");

  const Json& d = GetSection(s, "drone", "sim");
  const std::string dw = "sim.drone";
  DroneConfig& dc = w.drone;
  dc.tau_s = GetNumber(d, "tau_s", dc.tau_s, dw);
  dc.max_accel_mps2 = GetNumber(d, "max_accel_mps2", dc.max_accel_mps2, dw);
  dc.max_speed_mps = GetNumber(d, "max_speed_mps", dc.max_speed_mps, dw);
  dc.max_vertical_mps = GetNumber(d, "max_vertical_mps", dc.max_vertical_mps, dw);
  dc.max_yaw_rate_rps = GetNumber(d, "max_yaw_rate_rps", dc.max_yaw_rate_rps, dw);
  dc.endurance_s = GetNumber(d, "endurance_s", dc.endurance_s, dw);
  dc.drag_power = GetNumber(d, "drag_power", dc.drag_power, dw);
  dc.gust_sigma_mps = GetNumber(d, "gust_sigma_mps", dc.gust_sigma_mps, dw);
  dc.gust_tau_s = GetNumber(d, "gust_tau_s", dc.gust_tau_s, dw);
  // The camera mount angle is one key for real and simulated drones; the
  // simulated one looks 30 degrees down unless the configuration says.
  dc.gimbal_pitch_deg = GetNumber(GetSection(config, "vehicle", ""), "gimbal_pitch_deg",
                                  dc.gimbal_pitch_deg, "vehicle");
  dc.start_alt_m = GetNumber(d, "start_alt_m", dc.start_alt_m, dw);
  dc.start_distance_m = GetNumber(d, "start_distance_m", dc.start_distance_m, dw);
  if (!(dc.tau_s > 0 && dc.max_accel_mps2 > 0 && dc.endurance_s > 0 && dc.gust_tau_s > 0)) {
    throw Error(dw + ": tau_s, max_accel_mps2, endurance_s and gust_tau_s must be positive");
  }
  if (!(dc.gimbal_pitch_deg <= 0 && dc.gimbal_pitch_deg >= -90)) {
    throw Error("vehicle.gimbal_pitch_deg: must be in [-90, 0]");
  }

  const Json& b = GetSection(s, "behaviour", "sim");
  const std::string bw = "sim.behaviour";
  BehaviourConfig& bc = w.behaviour;
  bc.heading_noise_rps = GetNumber(b, "heading_noise_rps", bc.heading_noise_rps, bw);
  bc.turn_rate_per_s = GetNumber(b, "turn_rate_per_s", bc.turn_rate_per_s, bw);
  bc.walk_rate_per_s = GetNumber(b, "walk_rate_per_s", bc.walk_rate_per_s, bw);
  bc.walk_speed_mps = GetNumber(b, "walk_speed_mps", bc.walk_speed_mps, bw);
  bc.walk_duration_s = GetNumber(b, "walk_duration_s", bc.walk_duration_s, bw);
  bc.vigilance_rate_per_s = GetNumber(b, "vigilance_rate_per_s", bc.vigilance_rate_per_s, bw);
  bc.vigilance_duration_s = GetNumber(b, "vigilance_duration_s", bc.vigilance_duration_s, bw);
  bc.flee_duration_s = GetNumber(b, "flee_duration_s", bc.flee_duration_s, bw);
  bc.contagion = GetNumber(b, "contagion", bc.contagion, bw);
  bc.altitude_weight = GetNumber(b, "altitude_weight", bc.altitude_weight, bw);
  bc.flee_scale = GetNumber(b, "flee_scale", bc.flee_scale, bw);
  bc.fid_scale = GetNumber(b, "fid_scale", bc.fid_scale, bw);

  w.herd_spread_m = GetNumber(s, "herd_spread_m", 15.0, "sim");
  w.herd_distance_m = GetNumber(s, "herd_distance_m", 0.0, "sim");
  w.bushes = GetInt(s, "bushes", 0, "sim");
  w.bush_spread_m = GetNumber(s, "bush_spread_m", w.bush_spread_m, "sim");
  const int pop = GetInt(s, "population_seed", 1, "sim");
  if (pop < 0) throw Error("sim.population_seed: must be >= 0");
  w.population_seed = static_cast<uint64_t>(pop);
  if (w.bushes < 0 || w.bushes > 10000) throw Error("sim.bushes: must be in [0, 10000]");
  Json herd = s.contains("herd") ? s["herd"] : Herd("zebra", 12);
  if (!herd.is_array()) throw Error("sim.herd: expected a list of {species, count}");
  for (const Json& g : herd) {
    if (!g.is_object()) throw Error("sim.herd: expected a list of {species, count}");
    const std::string sp = GetString(g, "species", "zebra", "sim.herd[]");
    const int n = GetInt(g, "count", 1, "sim.herd[]");
    if (n < 0 || n > 1000) throw Error("sim.herd[].count: must be in [0, 1000]");
    const Species spec = SpeciesFromConfig(config, sp);
    for (int i = 0; i < n; ++i) w.herd.push_back(spec);
  }
  return w;
}

}  // namespace doac::sim
