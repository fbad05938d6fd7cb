// The simulated mission flown over loopback ARSDK, as a Parrot Anafi.
#include "eval/arsdk_mission.h"

#include <gtest/gtest.h>

#include "sim/scenario.h"

namespace doac {
namespace {

// doac's orbit profile on `single`, through AnafiVehicle and the simulated
// Anafi: PCMD percentages out, ARSDK events in, at the Anafi's own rates,
// and ground truth still calls a capture usable for re-identification.
TEST(ArsdkMission, OrbitProfileCapturesUsableImagesOverArsdk) {
  const Json cfg =
      SimMissionConfig(Json::object(), sim::LoadScenario("single"), {"sim.duration_s=90"});
  int usable = 0;
  for (uint64_t seed = 1; seed <= 3 && usable == 0; ++seed) {
    ArsdkLinkStats ls;
    const SimEpisodeResult r = RunArsdkMission({cfg, "orbit", seed, ""}, {}, &ls);
    usable += r.metrics.usable_captures;
    EXPECT_GT(r.metrics.frames, 100);
    EXPECT_EQ(r.metrics.standoff_violations, 0);
    // Every capture took a photo on the drone, over the acknowledged buffer.
    EXPECT_EQ(ls.photos, r.metrics.captures);
    // Every frame's PCMD crossed the socket (plus the background stream).
    EXPECT_GE(ls.pcmd_received, static_cast<uint64_t>(r.metrics.frames));
    EXPECT_GT(ls.events_received, 100u);
    EXPECT_EQ(ls.given_up, 0u);
    EXPECT_EQ(ls.unknown, 0u);
    EXPECT_TRUE(ls.final_state == "hovering" || ls.final_state == "flying") << ls.final_state;
  }
  EXPECT_GE(usable, 1);
}

}  // namespace
}  // namespace doac
