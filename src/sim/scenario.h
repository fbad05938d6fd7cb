// Scenarios: a scenario is a configuration overlay (usually only a `sim:`
// section) merged over the defaults, so a built-in scenario, a scenario file
// and `--set sim.x=y` are the same thing. Built-ins:
//
//   single    one zebra, grazing
//   herd      12 zebras grazing (the default)
//   skittish  6 zebras that flee early and often
//   bush      5 zebras among 14 bushes (occlusion)
//   giraffe   3 giraffes
//
// Keys (section sim): herd: [{species: zebra, count: 12}], herd_spread_m,
// herd_distance_m, bushes, bush_spread_m, origin.{lat_deg,lon_deg,alt_m},
// drone.*, behaviour.* (see world.h for names and defaults), duration_s, fps,
// restart_when_done, paper_yaw_scale, paper_forward_scale.
#ifndef DOAC_SIM_SCENARIO_H_
#define DOAC_SIM_SCENARIO_H_

#include <string>
#include <vector>

#include "core/config.h"
#include "sim/world.h"

namespace doac::sim {

// Names of the built-in scenarios.
const std::vector<std::string>& BuiltinScenarioNames();
// The overlay for a built-in name, or the parsed YAML/JSON file at `name_or_path`.
// Throws doac::Error ("--scenario X: unknown scenario (expected ...)").
Json LoadScenario(const std::string& name_or_path);

// How a mission runs in the simulator.
struct SimSettings {
  double duration_s = 120;            // flight time per episode
  double fps = 30;                    // camera / controller rate
  bool restart_when_done = false;     // a finished controller is started afresh (else: hover)
  double paper_yaw_scale = 2.0;       // paper's 0.15 -> 0.3 rad/s
  double paper_forward_scale = 20.0;  // paper's 0.10 -> 2 m/s
  // The appearance check's answers arrive this long after each question
  // (mission/appearance.h; a fixed delay so runs repeat).
  double appearance_latency_s = 0.5;
};
SimSettings SimSettingsFromConfig(const Json& config);

// The world description from the merged configuration. Throws doac::Error.
WorldConfig WorldConfigFromConfig(const Json& config);

}  // namespace doac::sim

#endif  // DOAC_SIM_SCENARIO_H_
