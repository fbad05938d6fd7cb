#include "vehicle/failsafe.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace doac {
namespace {

using A = FailsafeAction;
using C = FailsafeCondition;

// Everything healthy at `now`, in control, mid-band at home.
FailsafeInputs Healthy(double now) {
  FailsafeInputs in;
  in.now_s = now;
  in.last_perception_s = now;
  in.last_frame_s = now;
  in.last_heartbeat_s = now;
  in.telemetry.has_gps = in.telemetry.has_local = true;
  in.telemetry.alt_rel_m = 30;
  in.telemetry.battery_frac = 0.9;
  in.in_control = true;
  in.mode = "OFFBOARD";
  return in;
}

class FailsafeTest : public ::testing::Test {
 protected:
  FailsafeTest()
      : sup_(FailsafeConfig{}, [this](const FailsafeEvent& e) { log_.push_back(e.ToLine()); }) {}
  FailsafeDecision At(const FailsafeInputs& in) { return sup_.Update(in); }
  bool Logged(const std::string& needle) const {
    for (const std::string& l : log_) {
      if (l.find(needle) != std::string::npos) return true;
    }
    return false;
  }
  FailsafeSupervisor sup_;
  std::vector<std::string> log_;
};

TEST_F(FailsafeTest, HealthyFlightContinues) {
  const FailsafeDecision d = At(Healthy(1));
  EXPECT_EQ(d.action, A::kContinue);
  EXPECT_TRUE(d.may_command);
  EXPECT_TRUE(d.active.empty());
  EXPECT_TRUE(log_.empty());
}

TEST_F(FailsafeTest, StalePerceptionHoldsAndClearsOnTheNextFrame) {
  At(Healthy(10));
  FailsafeInputs in = Healthy(10.4);
  in.last_perception_s = 10;  // 0.4 s: within 0.5 s
  EXPECT_EQ(At(in).action, A::kContinue);
  in = Healthy(10.6);
  in.last_perception_s = 10;
  FailsafeDecision d = At(in);
  EXPECT_EQ(d.action, A::kHold);
  EXPECT_EQ(d.cause, C::kStalePerception);
  EXPECT_TRUE(Logged("action hold<-continue cause=stale_perception no processed frame for 0.60 s"));
  EXPECT_EQ(At(Healthy(10.7)).action, A::kContinue);
  EXPECT_TRUE(Logged("cleared stale_perception"));
  EXPECT_TRUE(Logged("action continue<-hold"));
}

TEST_F(FailsafeTest, PerceptionIsNotWatchedWhenThePhaseSaysSo) {
  FailsafeInputs in = Healthy(10);
  in.last_perception_s = -1e9;
  in.last_frame_s = -1e9;
  in.watch_perception = in.watch_video = false;
  EXPECT_EQ(At(in).action, A::kContinue);
}

TEST_F(FailsafeTest, LostHeartbeatHoldsAndClearsOnlyAfterTheRegainTime) {
  FailsafeInputs in = Healthy(20);
  in.last_heartbeat_s = 18.4;  // 1.6 s > 1.5 s
  EXPECT_EQ(At(in).cause, C::kLostHeartbeat);
  in = Healthy(20.5);  // fresh again, but for 0 s
  EXPECT_EQ(At(in).action, A::kHold);
  in = Healthy(21.2);  // fresh for 0.7 s < 1.0 s
  EXPECT_EQ(At(in).action, A::kHold);
  in = Healthy(21.6);  // fresh for 1.1 s
  EXPECT_EQ(At(in).action, A::kContinue);
  EXPECT_TRUE(Logged("cleared lost_heartbeat heartbeats back"));
}

TEST_F(FailsafeTest, HeartbeatLossRestartsTheRegainTimer) {
  FailsafeInputs in = Healthy(20);
  in.last_heartbeat_s = 18;
  At(in);
  At(Healthy(20.5));  // fresh since 20.5
  in = Healthy(21.0);
  in.last_heartbeat_s = 19.4;  // lost again
  At(in);
  EXPECT_EQ(At(Healthy(21.8)).action, A::kHold);  // fresh since 21.8 only
  EXPECT_EQ(At(Healthy(22.9)).action, A::kContinue);
}

TEST_F(FailsafeTest, VideoErrorFromAnotherThreadHoldsUntilAFrameArrives) {
  At(Healthy(5));
  sup_.Report(C::kVideoError, "rtsp://cam/live: read error");
  FailsafeInputs in = Healthy(5.1);
  in.last_frame_s = 5.0;
  FailsafeDecision d = At(in);
  EXPECT_EQ(d.cause, C::kVideoError);
  EXPECT_EQ(d.message, "rtsp://cam/live: read error");
  in.now_s = 5.2;  // still no new frame
  EXPECT_EQ(At(in).action, A::kHold);
  in = Healthy(5.3);  // a frame at 5.3
  EXPECT_FALSE(At(in).Active(C::kVideoError));
}

TEST_F(FailsafeTest, VideoStallHoldsAndClearsOnTheNextFrame) {
  FailsafeInputs in = Healthy(8);
  in.last_frame_s = 6.9;
  in.last_perception_s = 7.8;
  const FailsafeDecision d = At(in);
  EXPECT_TRUE(d.Active(C::kVideoStall));
  EXPECT_EQ(d.action, A::kHold);
  EXPECT_FALSE(At(Healthy(8.1)).Active(C::kVideoStall));
}

TEST_F(FailsafeTest, BatteryLowReturnsBatteryCriticalLandsBothLatched) {
  FailsafeInputs in = Healthy(1);
  in.telemetry.battery_frac = 0.15;
  FailsafeDecision d = At(in);
  EXPECT_EQ(d.action, A::kReturn);
  EXPECT_EQ(d.cause, C::kBatteryLow);
  in.telemetry.battery_frac = 0.5;  // a sagging reading that recovers
  EXPECT_EQ(At(in).action, A::kReturn);
  in.telemetry.battery_frac = 0.05;
  d = At(in);
  EXPECT_EQ(d.action, A::kLand);
  EXPECT_EQ(d.cause, C::kBatteryCritical);
  EXPECT_TRUE(Logged("action land<-return cause=battery_critical battery 5 %"));
}

TEST(Failsafe, BatteryLowActionIsConfigurable) {
  SafetyConfig s;
  s.battery_action = "land";
  FailsafeSupervisor sup(FailsafeFromSafety(s));
  FailsafeInputs in = Healthy(1);
  in.telemetry.battery_frac = 0.15;
  EXPECT_EQ(sup.Update(in).action, A::kLand);
}

TEST_F(FailsafeTest, GeofenceBreachReturnsAndLatches) {
  FailsafeInputs in = Healthy(1);
  in.telemetry.north_m = 305;  // inside radius + margin (300 + 10)
  EXPECT_EQ(At(in).action, A::kContinue);
  in.telemetry.north_m = 311;
  const FailsafeDecision d = At(in);
  EXPECT_EQ(d.action, A::kReturn);
  EXPECT_EQ(d.cause, C::kGeofence);
  in.telemetry.north_m = 0;
  EXPECT_EQ(At(in).action, A::kReturn);
}

TEST_F(FailsafeTest, OperatorAbortHoldsWhileSet) {
  FailsafeInputs in = Healthy(1);
  in.operator_abort = true;
  EXPECT_EQ(At(in).cause, C::kOperatorAbort);
  in.operator_abort = false;
  EXPECT_EQ(At(in).action, A::kContinue);
}

TEST_F(FailsafeTest, LostPositionHoldsAndSaysWhatIsOff) {
  FailsafeInputs in = Healthy(1);
  in.telemetry.has_local = false;
  FailsafeDecision d = At(in);
  EXPECT_EQ(d.cause, C::kLostPosition);
  EXPECT_EQ(d.message, "no local position: geofence off");
  in = Healthy(2);
  in.telemetry.alt_rel_m = NAN;
  d = At(in);
  EXPECT_EQ(d.cause, C::kLostPosition);
  EXPECT_EQ(d.message, "no altitude: range estimate and altitude band off");
  EXPECT_EQ(At(Healthy(3)).action, A::kContinue);
}

TEST_F(FailsafeTest, SinkAndControlErrorsHoldAndLatch) {
  sup_.Report(C::kSinkError, "captures: No space left on device");
  FailsafeDecision d = At(Healthy(1));
  EXPECT_EQ(d.cause, C::kSinkError);
  EXPECT_EQ(At(Healthy(2)).action, A::kHold);
  sup_.Report(C::kControlError, "controller: bad state");
  EXPECT_TRUE(At(Healthy(3)).Active(C::kControlError));
  EXPECT_TRUE(Logged("raised sink_error captures: No space left on device"));
}

TEST_F(FailsafeTest, ReportIgnoresComputedConditions) {
  sup_.Report(C::kBatteryCritical, "not from a thread");
  EXPECT_EQ(At(Healthy(1)).action, A::kContinue);
}

TEST_F(FailsafeTest, PilotTakeoverYieldsLatchesAndResumesOnlyOnReengage) {
  At(Healthy(1));  // control mode seen
  FailsafeInputs in = Healthy(2);
  in.in_control = false;
  in.mode = "POSCTL";
  FailsafeDecision d = At(in);
  EXPECT_FALSE(d.may_command);
  EXPECT_TRUE(Logged("action yield<-continue cause=pilot_takeover"));
  EXPECT_NE(d.Describe().find("now POSCTL"), std::string::npos);
  // The pilot switches back to OFFBOARD: still latched.
  EXPECT_FALSE(At(Healthy(3)).may_command);
  sup_.Reengage();
  d = At(Healthy(4));
  EXPECT_TRUE(d.may_command);
  EXPECT_EQ(d.action, A::kContinue);
  EXPECT_TRUE(Logged("cleared pilot_takeover re-engaged by the operator"));
}

TEST_F(FailsafeTest, PilotTakeoverOutranksLand) {
  At(Healthy(1));
  FailsafeInputs in = Healthy(2);
  in.in_control = false;
  in.telemetry.battery_frac = 0.01;  // land, but the pilot has it
  const FailsafeDecision d = At(in);
  EXPECT_FALSE(d.may_command);
  EXPECT_TRUE(d.Active(C::kBatteryCritical));
}

TEST_F(FailsafeTest, NoTakeoverBeforeControlWasSeenOrAfterOwnReturn) {
  FailsafeInputs in = Healthy(1);
  in.in_control = false;  // handover not done yet
  EXPECT_TRUE(At(in).may_command);
  At(Healthy(2));
  in = Healthy(3);
  in.telemetry.battery_frac = 0.15;  // doac returns: RTL mode is not a pilot
  EXPECT_EQ(At(in).action, A::kReturn);
  in.in_control = false;
  in.mode = "AUTO.RTL";
  EXPECT_TRUE(At(in).may_command);
}

TEST_F(FailsafeTest, RefusedReturnEscalatesToLand) {
  FailsafeInputs in = Healthy(1);
  in.telemetry.battery_frac = 0.15;
  EXPECT_EQ(At(in).action, A::kReturn);
  sup_.OnCommandResult(A::kReturn,
                       VehicleResult::Fail(VehicleResult::kDenied, "NAV_RETURN_TO_LAUNCH denied"));
  const FailsafeDecision d = At(in);
  EXPECT_EQ(d.action, A::kLand);
  EXPECT_EQ(d.cause, C::kReturnRefused);
  EXPECT_EQ(d.message, "denied: NAV_RETURN_TO_LAUNCH denied");
}

TEST_F(FailsafeTest, PrecedenceTakesTheStrongestAndListsAll) {
  FailsafeInputs in = Healthy(10);
  in.last_perception_s = 0;    // hold
  in.operator_abort = true;    // hold
  in.telemetry.north_m = 400;  // return
  const FailsafeDecision d = At(in);
  EXPECT_EQ(d.action, A::kReturn);
  EXPECT_EQ(d.cause, C::kGeofence);
  EXPECT_EQ(d.active.size(), 3u);
  EXPECT_EQ(sup_.last().action, A::kReturn);
}

TEST(FailsafeNames, EveryConditionHasAName) {
  for (int i = 0; i < static_cast<int>(C::kCount); ++i) {
    EXPECT_STRNE(FailsafeConditionName(static_cast<C>(i)), "none") << i;
  }
  EXPECT_STREQ(FailsafeActionName(A::kReturn), "return");
}

}  // namespace
}  // namespace doac
