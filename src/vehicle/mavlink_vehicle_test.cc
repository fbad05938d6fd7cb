// The MAVLink vehicle against the simulated autopilot over real loopback UDP.
#include "vehicle/mavlink_vehicle.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "core/error.h"
#include "mavlink/messages.h"
#include "vehicle/safety.h"
#include "vehicle/sim_autopilot.h"

namespace doac {
namespace {

using std::chrono::milliseconds;

// An autopilot flying an empty world on a free port, in real time.
class Loopback {
 public:
  explicit Loopback(SimAutopilotConfig cfg) : world_(sim::WorldConfig{}, 1) {
    ap_ = std::make_unique<SimAutopilot>(&world_, "udp://:0", cfg);
    thread_ = std::thread([this] { ap_->Run(stop_, 100); });
  }
  ~Loopback() {
    stop_ = true;
    thread_.join();
  }
  std::string url() const { return "udp://127.0.0.1:" + std::to_string(ap_->port()); }
  SimAutopilot& ap() { return *ap_; }

 private:
  sim::World world_;
  std::unique_ptr<SimAutopilot> ap_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

MavlinkVehicleConfig FastClimb() {
  MavlinkVehicleConfig c;
  c.takeoff_climb_mps = 3.0;
  c.command_timeout_s = 0.5;
  return c;
}

TEST(MavlinkVehicle, Px4TakeoffStreamsBeforeOffboardThenArmsAndClimbs) {
  SimAutopilotConfig apc;
  apc.start_on_ground = true;
  Loopback lb(apc);
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.WaitConnected(3.0));
  EXPECT_EQ(v.autopilot(), mavlink::kMavAutopilotPx4);
  EXPECT_FALSE(v.GetStatus().armed);
  ASSERT_TRUE(v.Takeoff(3.0));
  EXPECT_GE(v.GetTelemetry().alt_rel_m, 2.4);
  std::this_thread::sleep_for(milliseconds(1100));  // next heartbeat
  const VehicleStatus s = v.GetStatus();
  EXPECT_TRUE(s.connected);
  EXPECT_TRUE(s.armed);
  EXPECT_TRUE(s.in_control);
  EXPECT_EQ(s.mode, "OFFBOARD");
}

TEST(MavlinkVehicle, Px4RefusesOffboardWithoutSetpointStream) {
  Loopback lb(SimAutopilotConfig{});
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.WaitConnected(3.0));
  const float p[7] = {1, 6, 0, 0, 0, 0, 0};
  EXPECT_EQ(v.CommandAndWait(mavlink::kCmdDoSetMode, p).code, VehicleResult::kTemporarilyRejected);
  v.StartOffboard();
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(v.CommandAndWait(mavlink::kCmdDoSetMode, p).code, VehicleResult::kOk);
}

TEST(MavlinkVehicle, ArduPilotGuidedTakeoffAndCameraTrigger) {
  SimAutopilotConfig apc;
  apc.flavour = "ardupilot";
  apc.start_on_ground = true;
  apc.climb_mps = 3.0;
  Loopback lb(apc);
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(3.0));
  EXPECT_EQ(v.autopilot(), mavlink::kMavAutopilotArdupilot);
  v.TriggerCamera();
  std::this_thread::sleep_for(milliseconds(200));
  EXPECT_EQ(lb.ap().camera_triggers(), 1);
}

TEST(MavlinkVehicle, StreamsBodyVelocityAtTheConfiguredRate) {
  Loopback lb(SimAutopilotConfig{});
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(5.0));  // already airborne at 20 m: mode + arm only
  Command c;
  c.forward = 1.5f;
  c.yaw_rate = 0.2f;
  const uint64_t before = lb.ap().setpoints_received();
  for (int i = 0; i < 10; ++i) {  // the caller refreshes within the timeout
    v.SendVelocity(c);
    std::this_thread::sleep_for(milliseconds(100));
  }
  const uint64_t got = lb.ap().setpoints_received() - before;
  EXPECT_GE(got, 15u);  // 20 Hz for 1 s, allowing for scheduling on a busy host
  EXPECT_FLOAT_EQ(lb.ap().last_setpoint().forward, 1.5f);
  EXPECT_FLOAT_EQ(lb.ap().last_setpoint().yaw_rate, 0.2f);
  EXPECT_GT(lb.ap().world().drone().vel.norm(), 0.5);  // it actually flies
  // Telemetry comes back decoded.
  const Telemetry t = v.GetTelemetry();
  EXPECT_TRUE(t.has_gps);
  EXPECT_TRUE(t.has_local);
  EXPECT_NEAR(t.lat_deg, 0.29, 0.01);
  EXPECT_NEAR(t.alt_rel_m, lb.ap().world().drone().altitude(), 0.5);
  EXPECT_NEAR(t.battery_frac, 1.0, 0.05);
}

TEST(MavlinkVehicle, QuietCallerGetsHoverSetpoints) {
  Loopback lb(SimAutopilotConfig{});
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(5.0));
  Command c;
  c.forward = 2.f;
  v.SendVelocity(c);
  std::this_thread::sleep_for(milliseconds(900));  // > setpoint_timeout_s
  EXPECT_FLOAT_EQ(lb.ap().last_setpoint().forward, 0.f);
}

TEST(MavlinkVehicle, LandDisarmsOnTouchdown) {
  SimAutopilotConfig apc;
  apc.start_on_ground = true;
  apc.descent_mps = 3;  // the airframe's limit, for a short test
  Loopback lb(apc);
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(2.0));
  ASSERT_TRUE(v.Land());
  std::this_thread::sleep_for(milliseconds(2500));
  EXPECT_FALSE(lb.ap().armed());
  EXPECT_LT(v.GetTelemetry().alt_rel_m, 0.7);  // the sim's skids: 0.5 m
}

// Killing the vehicle's radio: the safety layer, fed the link's heartbeat
// time, must turn motion into hover within heartbeat_timeout_s, and the
// vehicle must receive zero-velocity setpoints from then on.
TEST(MavlinkVehicle, LostHeartbeatStopsMotionWithinWatchdogTime) {
  Loopback lb(SimAutopilotConfig{});
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(5.0));
  SafetyLimiter lim{SafetyConfig{}};
  Command want;
  want.forward = 1.f;
  double killed_at = -1, stopped_at = -1;
  const double start = MonotonicSeconds();
  while (MonotonicSeconds() - start < 4.0) {
    const double now = v.Now();
    if (killed_at < 0 && now - start > 1.0) {
      lb.ap().set_transmitting(false);
      killed_at = now;
    }
    SafetyInputs in;
    in.now_s = now;
    in.last_perception_s = now;  // perception is fine; only the link dies
    in.last_heartbeat_s = v.GetStatus().last_heartbeat_s;
    in.telemetry = v.GetTelemetry();
    in.telemetry.battery_frac = 1;
    const SafetyResult r = lim.Filter(want, in);
    v.SendVelocity(r.cmd);
    if (killed_at < 0) {
      EXPECT_FALSE(r.hover) << r.Describe();
    } else if (stopped_at < 0 && lb.ap().last_setpoint().IsZero()) {
      stopped_at = now;
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
  ASSERT_GT(killed_at, 0);
  ASSERT_GT(stopped_at, 0) << "vehicle never received a hover setpoint";
  // The last heartbeat came up to 1 s before the kill, so the watchdog fires
  // between 0.5 and 1.5 s after it; allow one control period plus transit.
  EXPECT_LE(stopped_at - killed_at, 1.5 + 0.25);
  EXPECT_FALSE(v.GetStatus().connected);
}

TEST(OpenVehicle, RejectsMalformedUrls) {
  EXPECT_THROW(OpenVehicle("mavlink:tcp://x:1", Json::object()), Error);
  EXPECT_THROW(OpenVehicle("mavlink:udp://127.0.0.1:99999", Json::object()), Error);
  EXPECT_THROW(OpenVehicle("px4", Json::object()), Error);
  EXPECT_THROW(OpenVehicle("mavlink:udp://:14550", Json::parse(R"({"vehicle":{"setpoint_hz":2}})")),
               Error);
}

}  // namespace
}  // namespace doac
