// The simulated mission flown over ARSDK, as a Parrot Anafi: doac's
// AnafiVehicle on one side of a loopback link, the simulator as an Anafi
// (SimAnafi) on the other (simlink/arsdk_plant.h). Everything else is the
// in-process simulator's: mission loop, camera, perception noise for the
// same seed, ground-truth observer, files and metrics (eval/sim_mission.h).
//
//   SimEpisodeResult r = RunArsdkMission({cfg, "single", 7, ""});
#ifndef DOAC_EVAL_ARSDK_MISSION_H_
#define DOAC_EVAL_ARSDK_MISSION_H_

#include <functional>

#include "eval/sim_mission.h"
#include "simlink/arsdk_plant.h"

namespace doac {

struct ArsdkMissionOptions {
  int discovery_port = 0;  // the simulated Anafi's, on 127.0.0.1; 0 = any free
  bool realtime = false;   // pace frames at the camera rate
  // The drone reached through a SkyController whose pilot can take the
  // sticks (SimAnafiConfig::skycontroller); false: direct Wi-Fi.
  bool skycontroller = false;
  // Before each world step, on the loop's thread: the drone and the world's
  // time (fault injection, eval/sitl_chaos.h). Null: none.
  std::function<void(SimAnafi*, double)> before_step;
};

// Flies one mission over ARSDK: the same outputs as RunSimEpisode under
// out_dir, plus arsdk_link.json. Throws doac::Error when the link cannot be
// set up. `make` overrides MakeController (tests).
SimEpisodeResult RunArsdkMission(const SimEpisodeSpec& spec, const ArsdkMissionOptions& opts = {},
                                 ArsdkLinkStats* link = nullptr,
                                 const ControllerFactory& make = {});

}  // namespace doac

#endif  // DOAC_EVAL_ARSDK_MISSION_H_
