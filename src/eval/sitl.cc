#include "eval/sitl.h"

#include <ctime>

#include "core/atomic_file.h"
#include "sim/scenario.h"

namespace doac {
namespace {

// The link's threads work for the mission too, so SITL counts the process's CPU.
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

SimEpisodeResult RunSitlMission(const SimEpisodeSpec& spec, const SitlOptions& opts,
                                SitlLinkStats* link_stats, const ControllerFactory& make) {
  const double cpu0 = ProcessCpuSeconds();
  SitlPlantConfig pc = SitlPlantConfigFor(spec.config, opts.autopilot, opts.port, opts.realtime);
  pc.before_step = opts.before_step;
  SitlPlant plant(sim::WorldConfigFromConfig(spec.config), spec.seed, pc);
  SimEpisodeResult res = FlySimEpisode(
      spec, &plant, "sitl:" + opts.autopilot + ":seed" + std::to_string(spec.seed), make);
  plant.Finish();
  res.metrics.cpu_seconds = ProcessCpuSeconds() - cpu0;

  SitlLinkStats ls = plant.Stats();
  ls.hover_frames = static_cast<int>(res.mission.hover_commands);
  ls.hover_reasons = HoverReasons(res.mission.flags_seen);
  if (!spec.out_dir.empty()) {
    const SimEpisodeMetrics& m = res.metrics;
    const Json j = {
        {"setpoints_sent", ls.setpoints_sent},   {"setpoints_received", ls.setpoints_received},
        {"frames_received", ls.frames_received}, {"bad_crc", ls.bad_crc},
        {"camera_triggers", ls.camera_triggers}, {"hover_frames", ls.hover_frames},
        {"hover_reasons", ls.hover_reasons},     {"final_mode", ls.final_mode},
        {"autopilot", opts.autopilot},           {"captures", m.captures},
        {"usable_captures", m.usable_captures}};
    WriteFileAtomic(spec.out_dir + "/sitl_link.json", j.dump(2) + "\n");
  }
  if (link_stats) *link_stats = ls;
  return res;
}

}  // namespace doac
