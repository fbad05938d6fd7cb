// Software in the loop: the mission flies the simulator through a real UDP
// MAVLink connection on loopback. The simulated drone is a SimAutopilot (PX4
// or ArduPilot conventions); doac's side is the same MavlinkVehicle that
// flies real aircraft (simlink/plant.h, SitlPlant).
//
// Everything else is the in-process simulator's: the same mission loop,
// simulated camera and perception noise for the same seed, ground-truth
// observer, files and metrics (eval/sim_mission.h). Lockstep: each camera
// frame the setpoint goes out over UDP, the autopilot receives it, then the
// world advances one frame, so a mission runs faster than real time yet
// every command really crossed the socket.
//
//   SimEpisodeResult r = RunSitlMission({cfg, "orbit", 7, ""}, SitlOptions{});
#ifndef DOAC_EVAL_SITL_H_
#define DOAC_EVAL_SITL_H_

#include <cstdint>
#include <functional>
#include <string>

#include "eval/sim_mission.h"
#include "simlink/plant.h"  // SitlLinkStats

namespace doac {

struct SitlOptions {
  std::string autopilot = "px4";  // "px4" or "ardupilot"
  int port = 0;                   // autopilot's UDP port on 127.0.0.1; 0 = any free
  bool realtime = false;          // pace frames at the camera rate (for watching in a GCS)
  // Before each world step, on the loop's thread: the autopilot and the
  // world's time (fault injection, eval/sitl_chaos.h). Null: none.
  std::function<void(SimAutopilot*, double)> before_step;
};

// Flies one mission over MAVLink: the same configuration, seed, outputs
// (events.csv, captures/, safety.csv, captures_truth.csv, trajectory.png under
// out_dir, plus sitl_link.json) and metrics as RunSimEpisode. Throws
// doac::Error when the link cannot be set up or the autopilot refuses
// control. `make` overrides MakeController(spec.policy, ...) (tests).
SimEpisodeResult RunSitlMission(const SimEpisodeSpec& spec, const SitlOptions& opts = {},
                                SitlLinkStats* link = nullptr, const ControllerFactory& make = {});

}  // namespace doac

#endif  // DOAC_EVAL_SITL_H_
