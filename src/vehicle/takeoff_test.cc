#include "vehicle/takeoff.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "vehicle/fake_vehicle_test.h"

namespace doac {
namespace {

class TakeoffTest : public ::testing::Test {
 protected:
  TakeoffTest() : vehicle_(&clock_), limiter_(SafetyConfig{}), sup_(FailsafeConfig{}) {}
  TakeoffResult Run(double alt_m, double climb_mps = 3.0) {
    TakeoffOptions o;
    o.alt_m = alt_m;
    o.climb_mps = climb_mps;
    o.stop = &stop_;
    o.abort = &abort_;
    return RunTakeoff(&vehicle_, limiter_, &sup_, &clock_, o);
  }
  ManualClock clock_{100};
  FakeVehicle vehicle_;
  SafetyLimiter limiter_;
  FailsafeSupervisor sup_;
  std::atomic<bool> stop_{false}, abort_{false};
};

TEST_F(TakeoffTest, ClimbsThroughTheLimiterAndEndsInHover) {
  const TakeoffResult r = Run(20, 3.0);  // asks 3 m/s; safety allows 1 m/s
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GE(vehicle_.alt(), 19.5);
  EXPECT_LE(vehicle_.alt(), 20.1);
  EXPECT_LE(vehicle_.fastest_climb, SafetyConfig{}.max_vertical_mps + 1e-6);
  EXPECT_NEAR(r.seconds, 19.5, 0.2);  // 19.5 m at 1 m/s
  EXPECT_TRUE(vehicle_.cmd().IsZero());
}

TEST_F(TakeoffTest, RefusesNonsenseAltitudesWithOneLineNamingTheCeiling) {
  for (double bad : std::vector<double>{NAN, INFINITY, -5.0, 0.0, 1e9, 60.5}) {
    try {
      Run(bad);
      FAIL() << "accepted " << bad;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("--takeoff ", 0), 0u) << what;
      EXPECT_NE(what.find("safety.max_alt_m"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos);
    }
  }
  EXPECT_EQ(vehicle_.engages, 0);  // refused before anything flew
}

TEST_F(TakeoffTest, TheConfiguredCeilingRefusesAHigherTakeoff) {
  SafetyConfig s;
  s.max_alt_m = 20;
  const SafetyLimiter low(s);
  TakeoffOptions o;
  o.alt_m = 40;
  EXPECT_THROW(RunTakeoff(&vehicle_, low, &sup_, &clock_, o), Error);
  o.alt_m = 20;
  EXPECT_TRUE(RunTakeoff(&vehicle_, low, &sup_, &clock_, o).ok());
}

TEST_F(TakeoffTest, StopFlagEndsTheClimbAtOnce) {
  int climbs_after_stop = 0;
  vehicle_.on_setpoint = [&](FakeVehicle* v) {
    if (stop_) climbs_after_stop += v->cmd().vertical < 0;
    if (v->alt() > 5) stop_ = true;
  };
  const TakeoffResult r = Run(40);
  EXPECT_EQ(r.end, TakeoffResult::kStopped);
  EXPECT_EQ(climbs_after_stop, 0);
  EXPECT_TRUE(vehicle_.cmd().IsZero());
  EXPECT_LT(vehicle_.alt(), 6);
  EXPECT_NE(r.message.find("signal"), std::string::npos);
}

TEST_F(TakeoffTest, OperatorAbortHoldsAndTheTimeIsBounded) {
  abort_ = true;
  const TakeoffResult r = Run(10, 1.0);
  EXPECT_EQ(r.end, TakeoffResult::kTimeout);
  EXPECT_EQ(vehicle_.climb_setpoints, 0);
  EXPECT_NEAR(r.seconds, 10 + 2 * 10 / 1.0, 0.1);
}

TEST_F(TakeoffTest, AStuckVehicleTimesOut) {
  vehicle_.stuck = true;
  const TakeoffResult r = Run(5, 1.0);
  EXPECT_EQ(r.end, TakeoffResult::kTimeout);
  EXPECT_NEAR(r.seconds, 20, 0.1);
  EXPECT_NE(r.message.find("did not reach 5.0 m within 20 s"), std::string::npos) << r.message;
  EXPECT_TRUE(vehicle_.cmd().IsZero());
}

TEST_F(TakeoffTest, PilotTakeoverStopsCommandingWithinOnePeriod) {
  int after = 0;
  bool taken = false;
  vehicle_.on_setpoint = [&](FakeVehicle* v) {
    if (taken) ++after;
    if (!taken && v->alt() > 3) {
      v->PilotTakesOver();
      taken = true;
    }
  };
  const TakeoffResult r = Run(20);
  EXPECT_EQ(r.end, TakeoffResult::kPilotTakeover);
  EXPECT_EQ(after, 0);  // the next period sends nothing
  EXPECT_FALSE(vehicle_.streaming());
  EXPECT_FALSE(sup_.last().may_command);  // latched for the mission that follows
}

TEST_F(TakeoffTest, CriticalBatteryLandsInsteadOfClimbing) {
  vehicle_.on_setpoint = [](FakeVehicle* v) {
    if (v->alt() > 4) v->battery = 0.05;
  };
  const TakeoffResult r = Run(20);
  EXPECT_EQ(r.end, TakeoffResult::kFailsafe);
  EXPECT_EQ(vehicle_.lands, 1);
  EXPECT_TRUE(r.vehicle.ok());
  EXPECT_NE(r.message.find("battery_critical"), std::string::npos) << r.message;
}

TEST_F(TakeoffTest, LostHeartbeatHoldsTheClimbUntilTheLinkIsBack) {
  int held = 0;
  vehicle_.on_setpoint = [&](FakeVehicle* v) {
    if (v->alt() > 3 && held == 0) v->heartbeat = false;
    if (!v->heartbeat && v->cmd().IsZero() && ++held > 40) v->heartbeat = true;
  };
  const TakeoffResult r = Run(10);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_GT(held, 40);
}

TEST_F(TakeoffTest, RefusedEngageIsReportedWithTheVehicleResult) {
  vehicle_.engage_result =
      VehicleResult::Fail(VehicleResult::kTemporarilyRejected, "DO_SET_MODE temporarily rejected");
  const TakeoffResult r = Run(10);
  EXPECT_EQ(r.end, TakeoffResult::kRefused);
  EXPECT_EQ(r.vehicle.code, VehicleResult::kTemporarilyRejected);
  EXPECT_EQ(r.message, "take-off: temporarily_rejected: DO_SET_MODE temporarily rejected");
}

TEST_F(TakeoffTest, AnAutopilotClimbIsStoppedByHoldPosition) {
  vehicle_.autopilot_climb = true;
  vehicle_.on_setpoint = [&](FakeVehicle* v) {
    if (v->alt() > 2) stop_ = true;
  };
  const TakeoffResult r = Run(30);
  EXPECT_EQ(r.end, TakeoffResult::kStopped);
  EXPECT_EQ(vehicle_.holds, 1);
  EXPECT_EQ(vehicle_.climb_setpoints, 0);  // the autopilot climbs, not setpoints
}

TEST_F(TakeoffTest, AlreadyHighEnoughOnlyEngages) {
  vehicle_.on_setpoint = nullptr;
  EXPECT_TRUE(Run(20).ok());
  const int before = vehicle_.climb_setpoints;
  EXPECT_TRUE(Run(15).ok());
  EXPECT_EQ(vehicle_.climb_setpoints, before);
}

TEST(VehicleTakeoff, TheCompatibilityPathRefusesAbsurdAltitudes) {
  ManualClock clock;
  FakeVehicle v(&clock);
  EXPECT_THROW(v.Takeoff(1e9), Error);
  EXPECT_THROW(v.Takeoff(NAN), Error);
  EXPECT_EQ(v.engages, 0);
}

}  // namespace
}  // namespace doac
