// The simulated mission flown through WildBridge, as a DJI drone: doac's
// WildbridgeVehicle on one side of a loopback link, the simulator as the
// WildBridge app (SimWildbridge) on the other (simlink/wildbridge_plant.h).
// Everything else is the in-process simulator's: mission loop, camera,
// perception noise for the same seed, ground-truth observer, files and
// metrics (eval/sim_mission.h).
//
//   SimEpisodeResult r = RunWildbridgeMission({cfg, "single", 7, ""});
#ifndef DOAC_EVAL_WILDBRIDGE_MISSION_H_
#define DOAC_EVAL_WILDBRIDGE_MISSION_H_

#include "eval/sim_mission.h"
#include "simlink/wildbridge_plant.h"

namespace doac {

struct WildbridgeMissionOptions {
  bool realtime = false;  // pace frames at the camera rate
};

// Flies one mission through WildBridge: the same outputs as RunSimEpisode
// under out_dir, plus wildbridge_link.json. Throws doac::Error when the link
// cannot be set up. `make` overrides MakeController (tests).
SimEpisodeResult RunWildbridgeMission(const SimEpisodeSpec& spec,
                                      const WildbridgeMissionOptions& opts = {},
                                      WildbridgeLinkStats* link = nullptr,
                                      const ControllerFactory& make = {});

}  // namespace doac

#endif  // DOAC_EVAL_WILDBRIDGE_MISSION_H_
