// The simulated Anafi's fault hooks as doac's AnafiVehicle sees them, flown
// in lockstep through ArsdkPlant (the world moves only when the test says,
// on sim time): a lost GPS fix, a dead radio, and a SkyController whose
// pilot takes the sticks and gives them back when doac asks.
#include "simlink/arsdk_plant.h"

#include <gtest/gtest.h>

#include "arsdk/messages.h"
#include "sim/scenario.h"
#include "simlink/chaos_target.h"

namespace doac {
namespace {

constexpr double kFrame = 1.0 / 30;

sim::WorldConfig QuietWorld() {
  sim::WorldConfig w = sim::WorldConfigFromConfig(Json::object());
  w.drone.gust_sigma_mps = 0;
  w.herd.clear();
  return w;
}

// An ArsdkPlant behind a SkyController, with its drone as a ChaosTarget.
class Lockstep {
 public:
  Lockstep() {
    ArsdkPlantConfig pc;
    pc.drone.skycontroller = true;
    pc.before_step = [this](SimAnafi* d, double) {
      if (!target_) target_ = ChaosTargetOf(d);
    };
    plant_ = std::make_unique<ArsdkPlant>(QuietWorld(), 5, pc);
    Frames(1);
  }
  Vehicle& vehicle() { return plant_->vehicle(); }
  ChaosTarget& drone() { return *target_; }
  // Steps `n` frames, doac hovering each (as the mission loop's hold).
  void Frames(int n) {
    for (int i = 0; i < n; ++i) {
      vehicle().Hover();
      plant_->Advance(kFrame);
    }
  }
  // Frames until `pred` holds; the sim seconds it took, or -1 after `max_s`.
  double Until(const std::function<bool()>& pred, double max_s) {
    for (int i = 0; i * kFrame <= max_s; ++i) {
      if (pred()) return i * kFrame;
      Frames(1);
    }
    return -1;
  }

 private:
  std::unique_ptr<ArsdkPlant> plant_;
  std::unique_ptr<ChaosTarget> target_;
};

TEST(ArsdkPlant, ThroughASkyControllerDoacHasThePilotingSourceAfterTheHandOver) {
  Lockstep ls;
  EXPECT_TRUE(ls.drone().InControl());
  const VehicleStatus s = ls.vehicle().GetStatus();
  EXPECT_TRUE(s.in_control) << s.mode;
  EXPECT_TRUE(s.connected);
}

TEST(ArsdkPlant, APilotTakingTheSticksTakesControlUntilDoacAsksForItBack) {
  Lockstep ls;
  ls.drone().PilotTakeover();
  // The event is sent at once: doac sees it before the next frame.
  const double t = ls.Until([&] { return !ls.vehicle().GetStatus().in_control; }, 1.0);
  ASSERT_GE(t, 0);
  EXPECT_LE(t, 2 * kFrame);
  EXPECT_FALSE(ls.drone().InControl());
  EXPECT_NE(ls.vehicle().GetStatus().mode.find("SkyController"), std::string::npos);
  // The re-engage asks for the source and gets it (the drone answers while
  // the world stands still).
  ls.vehicle().StartOffboard();
  const VehicleResult r = ls.vehicle().Engage();
  ASSERT_TRUE(r) << r.ToString();
  EXPECT_TRUE(ls.drone().InControl());
  EXPECT_TRUE(ls.vehicle().GetStatus().in_control);
}

TEST(ArsdkPlant, ALostFixIsNoPositionUntilItIsBack) {
  Lockstep ls;
  ASSERT_TRUE(ls.vehicle().GetTelemetry().has_local);
  ls.drone().SetPositionValid(false);
  // PositionChanged comes at 1 Hz: the next one says 500 (no fix).
  const double lost = ls.Until([&] { return !ls.vehicle().GetTelemetry().has_local; }, 2.0);
  ASSERT_GE(lost, 0);
  EXPECT_LE(lost, 1.0 + kFrame);
  EXPECT_FALSE(ls.vehicle().GetTelemetry().has_gps);
  ls.drone().SetPositionValid(true);
  const double back = ls.Until([&] { return ls.vehicle().GetTelemetry().has_local; }, 2.0);
  ASSERT_GE(back, 0);
  EXPECT_LE(back, 1.0 + kFrame);
}

TEST(ArsdkPlant, ADeadRadioIsALostLinkAfterTheHeartbeatTimeout) {
  Lockstep ls;
  ls.drone().SetTransmitting(false);
  const double t = ls.Until([&] { return !ls.vehicle().GetStatus().connected; }, 3.0);
  ASSERT_GE(t, 0);
  EXPECT_NEAR(t, 1.5, 0.1);  // safety.heartbeat_timeout_s, on sim time
  ls.drone().SetTransmitting(true);
  EXPECT_GE(ls.Until([&] { return ls.vehicle().GetStatus().connected; }, 1.5), 0);
}

TEST(ArsdkPlant, BatteryInjectedAtTheNextStepReachesDoac) {
  Lockstep ls;
  ls.drone().SetBattery(0.15);
  const double t = ls.Until([&] { return ls.vehicle().GetTelemetry().battery_frac <= 0.15; }, 1.0);
  ASSERT_GE(t, 0);
  // An event on the acknowledged buffer, one in flight: it may wait a few
  // frames behind others (the chaos flight's bound: 0.5 s).
  EXPECT_LE(t, 0.5);
}

}  // namespace
}  // namespace doac
