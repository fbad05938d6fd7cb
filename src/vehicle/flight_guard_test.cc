#include "vehicle/flight_guard.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "vehicle/fake_vehicle_test.h"

namespace doac {
namespace {

class FlightGuardTest : public ::testing::Test {
 protected:
  FlightGuardTest()
      : vehicle_(&clock_),
        sup_(FailsafeConfig{}, [this](const FailsafeEvent& e) { log_.push_back(e.ToLine()); }),
        guard_(&vehicle_, &sup_) {
    vehicle_.Engage();
    vehicle_.SetAltitude(30);
  }
  // One control period with fresh perception and video; true when the loop
  // may send its own command (which it then does, like a mission would).
  bool Logged(const std::string& needle) const {
    for (const std::string& l : log_) {
      if (l.find(needle) != std::string::npos) return true;
    }
    return false;
  }
  bool Tick(double dt = 0.05) {
    clock_.Advance(dt);
    LoopState s;
    s.now_s = clock_.Now();
    s.last_perception_s = s.last_frame_s = perception_ ? s.now_s : s.now_s - 10;
    decision_ = guard_.Check(s);
    const bool may = guard_.Enforce(decision_, s.now_s);
    if (may) {
      Command c;
      c.forward = 1;
      vehicle_.SendVelocity(c);
    }
    return may;
  }
  ManualClock clock_{50};
  FakeVehicle vehicle_;
  std::vector<std::string> log_;
  FailsafeSupervisor sup_;
  FlightGuard guard_;
  FailsafeDecision decision_;
  bool perception_ = true;
};

TEST_F(FlightGuardTest, HealthyLoopSendsItsOwnCommand) {
  EXPECT_TRUE(Tick());
  EXPECT_FLOAT_EQ(vehicle_.cmd().forward, 1);
}

TEST_F(FlightGuardTest, HoldSendsZeroAndResumesWhenCleared) {
  Tick();
  perception_ = false;
  EXPECT_FALSE(Tick());
  EXPECT_EQ(decision_.cause, FailsafeCondition::kStalePerception);
  EXPECT_TRUE(vehicle_.cmd().IsZero());
  EXPECT_TRUE(vehicle_.streaming());  // hold keeps streaming
  perception_ = true;
  EXPECT_TRUE(Tick());
}

TEST_F(FlightGuardTest, HeartbeatAgeIsMovedOntoTheLoopClock) {
  vehicle_.heartbeat = false;  // the fake's last heartbeat: t = 0 on its clock
  clock_.Advance(1.0);
  LoopState s;
  s.now_s = 1000;  // a loop clock with another origin
  const FailsafeInputs in = guard_.Inputs(s);
  EXPECT_NEAR(s.now_s - in.last_heartbeat_s, clock_.Now(), 1e-9);
}

TEST_F(FlightGuardTest, BatteryLowReturnsOnceAndTheMissionIsOver) {
  Tick();
  vehicle_.battery = 0.15;
  EXPECT_FALSE(Tick());
  EXPECT_EQ(vehicle_.returns, 1);
  EXPECT_TRUE(guard_.handed_off());
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(Tick());
  EXPECT_EQ(vehicle_.returns, 1);      // once, not every period
  EXPECT_TRUE(decision_.may_command);  // leaving OFFBOARD for RTL is not a pilot
  vehicle_.battery = 0.05;
  Tick();
  EXPECT_EQ(vehicle_.lands, 1);  // critical: land, even after the return
}

TEST_F(FlightGuardTest, RefusedReturnEscalatesToLand) {
  Tick();
  vehicle_.return_result = VehicleResult::Fail(VehicleResult::kDenied, "no home position");
  vehicle_.battery = 0.15;
  Tick();  // return refused
  EXPECT_EQ(vehicle_.returns, 1);
  EXPECT_FALSE(guard_.handed_off());
  EXPECT_TRUE(vehicle_.cmd().IsZero());
  Tick();  // the supervisor escalates
  EXPECT_EQ(decision_.action, FailsafeAction::kLand);
  EXPECT_EQ(decision_.cause, FailsafeCondition::kReturnRefused);
  EXPECT_EQ(vehicle_.lands, 1);
  EXPECT_TRUE(guard_.handed_off());
}

TEST_F(FlightGuardTest, RefusedLandIsRetriedEverySecondHoveringMeanwhile) {
  Tick();
  vehicle_.land_result = VehicleResult::Fail(VehicleResult::kTemporarilyRejected, "busy");
  vehicle_.battery = 0.05;
  for (int i = 0; i < 30; ++i) Tick();  // 1.5 s
  EXPECT_EQ(vehicle_.lands, 2);
  EXPECT_EQ(guard_.last_command().code, VehicleResult::kTemporarilyRejected);
  EXPECT_TRUE(vehicle_.cmd().IsZero());
}

TEST_F(FlightGuardTest, PilotTakeoverStopsStreamingUntilReengaged) {
  Tick();
  vehicle_.PilotTakesOver();
  const int before = vehicle_.setpoints;
  EXPECT_FALSE(Tick());
  EXPECT_FALSE(vehicle_.streaming());
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(Tick());
  EXPECT_EQ(vehicle_.setpoints, before);  // not even a hover
  EXPECT_EQ(vehicle_.stops, 1);
  sup_.Reengage();
  EXPECT_TRUE(Tick());
  EXPECT_EQ(vehicle_.engages, 2);  // taken back explicitly
  EXPECT_TRUE(vehicle_.streaming());
}

TEST_F(FlightGuardTest, ControlErrorHoversAndLatches) {
  Tick();
  LoopState now;
  now.now_s = clock_.Now();
  now.last_perception_s = now.last_frame_s = now.now_s;
  guard_.OnControlError("controller: bad state", now);
  EXPECT_TRUE(vehicle_.cmd().IsZero());
  EXPECT_TRUE(Logged("action hold<-continue cause=control_error controller: bad state"));
  EXPECT_FALSE(Tick());
  EXPECT_EQ(decision_.cause, FailsafeCondition::kControlError);
  EXPECT_FALSE(Tick());
}

}  // namespace
}  // namespace doac
