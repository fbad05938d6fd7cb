// The simulated mission flown through WildBridge, as a DJI drone.
#include "eval/wildbridge_mission.h"

#include <gtest/gtest.h>

#include "eval/sim_mission.h"
#include "sim/scenario.h"

namespace doac {
namespace {

// doac's orbit profile on `single`, through WildbridgeVehicle and the
// simulated app: virtual sticks over HTTP out, JSON telemetry lines in, and
// ground truth still calls a capture usable; the same seed flies the same
// mission as the in-process simulator.
TEST(WildbridgeMission, OrbitProfileCapturesWhatTheInProcessSimulatorCaptures) {
  const Json cfg =
      SimMissionConfig(Json::object(), sim::LoadScenario("single"), {"sim.duration_s=90"});
  WildbridgeLinkStats ls;
  const SimEpisodeResult r = RunWildbridgeMission({cfg, "orbit", 1, ""}, {}, &ls);
  const SimEpisodeResult inproc = RunSimEpisode({cfg, "orbit", 1, ""});
  EXPECT_GE(r.metrics.usable_captures, 1);
  EXPECT_EQ(r.metrics.usable_captures, inproc.metrics.usable_captures);
  EXPECT_EQ(r.metrics.standoff_violations, 0);
  EXPECT_EQ(ls.build, "may2026");
  // Every frame's stick was answered (plus the background stream), and every
  // step's telemetry line reached doac.
  EXPECT_GE(ls.sticks_received, static_cast<uint64_t>(r.metrics.frames));
  EXPECT_EQ(ls.sticks_failed, 0u);
  EXPECT_GE(ls.lines_distinct, static_cast<uint64_t>(r.metrics.frames));
  EXPECT_EQ(ls.lines_refused, 0u);
  EXPECT_EQ(ls.final_mode, "VIRTUAL_STICK");
}

}  // namespace
}  // namespace doac
