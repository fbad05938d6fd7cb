// A chaos flight: software in the loop for a long stretch of flight time
// with faults injected at random from a seed (simlink/chaos.h), checking
// that every fault is answered by the failsafe supervisor within its bound
// (docs/flight.md, "Fault table" for MAVLink, "Fault table (Anafi)" for
// ARSDK), that memory stays flat and that no record is lost or torn.
//
// The link is ChaosConfig::link: over MAVLink doac's MavlinkVehicle flies
// the simulated PX4 / ArduPilot (eval/sitl.h); over ARSDK doac's AnafiVehicle
// flies the simulated Anafi reached through a SkyController, so its pilot
// can take over (eval/arsdk_mission.h). The schedule, the checks and
// chaos.json are the same for both.
//
// A battery fault makes the drone return or land and a full disk latches
// sink_error: each ends its sortie. The flight then goes on with a fresh
// sortie (a new world and drone: the battery swapped, the drone
// relaunched) until the flight time is flown; time on the ground is not
// counted. Each sortie writes its mission files to out_dir/sortie_NN/ (plus
// failsafe.log, the supervisor's log); out_dir/chaos.json holds the summary.
//
//   ChaosFlightOptions o;
//   o.out_dir = "out/chaos";
//   o.chaos.link = ChaosLink::kArsdk;
//   ChaosFlightResult r = RunSitlChaosFlight(cfg, "orbit", 1, o);
#ifndef DOAC_EVAL_SITL_CHAOS_H_
#define DOAC_EVAL_SITL_CHAOS_H_

#include <cstdint>
#include <functional>
#include <string>

#include "core/config.h"
#include "simlink/chaos.h"

namespace doac {

struct ChaosFlightOptions {
  double flight_s = 3600;                       // flight time over all sorties
  ChaosConfig chaos;                            // its `link` picks MAVLink or ARSDK
  std::string autopilot = "px4";                // MAVLink: "px4" or "ardupilot"; ARSDK: unused
  std::string out_dir;                          // required
  double rss_every_s = 30;                      // flight clock between VmRSS samples
  double rss_baseline_s = 300;                  // memory must stay flat after this much flight
  double rss_max_growth_pct = 5;                // from the sample at rss_baseline_s to the end
  std::function<void(const std::string&)> log;  // one line per sortie; default stderr
};

struct ChaosFlightResult {
  Json summary;     // what chaos.json holds
  bool ok = false;  // every fault within bound, memory flat, every record whole
};

// Flies the chaos flight with `policy` over `config` (a merged simulator
// configuration, SimMissionConfig), sortie k on seed seed + k - 1. Writes
// out_dir/chaos.json. Throws doac::Error when a sortie cannot fly at all.
ChaosFlightResult RunSitlChaosFlight(const Json& config, const std::string& policy, uint64_t seed,
                                     const ChaosFlightOptions& opts);

// The summary as a Markdown table: per fault injected, answered within its
// bound, max time to action against the bound; then memory and records.
std::string ChaosTable(const Json& summary);

// VmRSS of this process in KiB (/proc/self/status); -1 when unreadable.
long ReadRssKib();

}  // namespace doac

#endif  // DOAC_EVAL_SITL_CHAOS_H_
