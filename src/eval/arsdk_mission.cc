#include "eval/arsdk_mission.h"

#include "core/atomic_file.h"
#include "sim/scenario.h"

namespace doac {

SimEpisodeResult RunArsdkMission(const SimEpisodeSpec& spec, const ArsdkMissionOptions& opts,
                                 ArsdkLinkStats* link, const ControllerFactory& make) {
  ArsdkPlantConfig pc;
  pc.discovery_port = opts.discovery_port;
  pc.realtime = opts.realtime;
  pc.drone.skycontroller = opts.skycontroller;
  pc.before_step = opts.before_step;
  pc.vehicle = AnafiVehicleFromConfig(spec.config);
  ArsdkPlant plant(sim::WorldConfigFromConfig(spec.config), spec.seed, pc);
  SimEpisodeResult res =
      FlySimEpisode(spec, &plant, "arsdk:anafi:seed" + std::to_string(spec.seed), make);
  plant.Finish();
  const ArsdkLinkStats ls = plant.Stats();
  if (!spec.out_dir.empty()) {
    const Json j = {{"pcmd_sent", ls.pcmd_sent},
                    {"pcmd_received", ls.pcmd_received},
                    {"pcmd_saturated", ls.pcmd_saturated},
                    {"events_received", ls.events_received},
                    {"retransmits", ls.retransmits},
                    {"given_up", ls.given_up},
                    {"unknown", ls.unknown},
                    {"photos", ls.photos},
                    {"final_state", ls.final_state},
                    {"captures", res.metrics.captures},
                    {"usable_captures", res.metrics.usable_captures}};
    WriteFileAtomic(spec.out_dir + "/arsdk_link.json", j.dump(2) + "\n");
  }
  if (link) *link = ls;
  return res;
}

}  // namespace doac
