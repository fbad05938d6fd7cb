#include "eval/wildbridge_mission.h"

#include "core/atomic_file.h"
#include "sim/scenario.h"

namespace doac {

SimEpisodeResult RunWildbridgeMission(const SimEpisodeSpec& spec,
                                      const WildbridgeMissionOptions& opts,
                                      WildbridgeLinkStats* link, const ControllerFactory& make) {
  const WildbridgePlantConfig pc = WildbridgePlantConfigFor(spec.config, opts.realtime);
  WildbridgePlant plant(sim::WorldConfigFromConfig(spec.config), spec.seed, pc);
  SimEpisodeResult res =
      FlySimEpisode(spec, &plant, "wildbridge:dji:seed" + std::to_string(spec.seed), make);
  plant.Finish();
  const WildbridgeLinkStats ls = plant.Stats();
  if (!spec.out_dir.empty()) {
    const Json j = {{"build", ls.build},
                    {"sticks_sent", ls.sticks_sent},
                    {"sticks_received", ls.sticks_received},
                    {"sticks_failed", ls.sticks_failed},
                    {"sticks_saturated", ls.sticks_saturated},
                    {"requests", ls.requests},
                    {"lines_sent", ls.lines_sent},
                    {"lines_received", ls.lines_received},
                    {"lines_distinct", ls.lines_distinct},
                    {"lines_refused", ls.lines_refused},
                    {"final_mode", ls.final_mode},
                    {"captures", res.metrics.captures},
                    {"usable_captures", res.metrics.usable_captures}};
    WriteFileAtomic(spec.out_dir + "/wildbridge_link.json", j.dump(2) + "\n");
  }
  if (link) *link = ls;
  return res;
}

}  // namespace doac
