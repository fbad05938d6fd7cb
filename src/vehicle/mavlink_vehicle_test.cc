// The MAVLink vehicle against the simulated autopilot over real loopback UDP.
#include "vehicle/mavlink_vehicle.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <thread>

#include "core/clock.h"
#include "core/error.h"
#include "mavlink/messages.h"
#include "simlink/sim_autopilot.h"
#include "vehicle/safety.h"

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

// Waits until `done` holds (true) or `timeout_s` of wall time pass (false):
// these tests talk over real sockets to an autopilot running in real time,
// so they wait for events, never for fixed times.
bool Eventually(const std::function<bool()>& done, double timeout_s = 5.0) {
  const double give_up = MonotonicSeconds() + timeout_s;
  while (!done()) {
    if (MonotonicSeconds() > give_up) return false;
    std::this_thread::yield();
  }
  return true;
}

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
  ASSERT_TRUE(Eventually([&] { return v.GetStatus().in_control; }));  // the next heartbeat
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
  const uint64_t got = lb.ap().setpoints_received();
  ASSERT_TRUE(Eventually([&] { return lb.ap().setpoints_received() > got; }));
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
  EXPECT_TRUE(Eventually([&] { return lb.ap().camera_triggers() == 1; }));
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
  const double sent = MonotonicSeconds();
  v.SendVelocity(c);
  ASSERT_TRUE(Eventually([&] { return lb.ap().last_setpoint().forward == 2.f; }));
  ASSERT_TRUE(Eventually([&] { return lb.ap().last_setpoint().forward == 0.f; }));
  EXPECT_GE(MonotonicSeconds() - sent, 0.45);  // not before setpoint_timeout_s (0.5 s)
}

TEST(MavlinkVehicle, LandDisarmsOnTouchdown) {
  SimAutopilotConfig apc;
  apc.start_on_ground = true;
  apc.descent_mps = 3;  // the airframe's limit, for a short test
  Loopback lb(apc);
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(2.0));
  ASSERT_TRUE(v.Land());
  EXPECT_TRUE(Eventually([&] { return !lb.ap().armed(); }));
  // The telemetry stream may still carry a sample from just before touchdown.
  EXPECT_TRUE(Eventually([&] { return v.GetTelemetry().alt_rel_m < 0.7; }))
      << v.GetTelemetry().alt_rel_m;  // the sim's skids: 0.5 m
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

TEST(MavlinkVehicle, HoverAfterStopOffboardNeverRestartsTheStream) {
  Loopback lb(SimAutopilotConfig{});
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(5.0));  // airborne already: engage only
  ASSERT_TRUE(v.GetStatus().streaming);
  ASSERT_TRUE(v.StopOffboard());
  const uint64_t before = v.setpoints_sent();
  v.Hover();
  Command c;
  c.forward = 1;
  v.SendVelocity(c);
  EXPECT_FALSE(v.GetStatus().streaming);
  EXPECT_EQ(v.setpoints_sent(), before);  // nothing went out
  ASSERT_TRUE(v.StartOffboard());         // only this restarts it
  v.Hover();
  EXPECT_EQ(v.setpoints_sent(), before + 1);
}

TEST(MavlinkVehicle, PilotLeavingTheControlModeStopsTheStreamAtOnce) {
  Loopback lb(SimAutopilotConfig{});
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(5.0));
  ASSERT_TRUE(Eventually([&] { return v.GetStatus().in_control; }));
  lb.ap().SimulatePilotTakeover();  // reported by the next heartbeat (1 Hz)
  ASSERT_TRUE(Eventually([&] { return !v.GetStatus().in_control; }));
  EXPECT_FALSE(v.GetStatus().streaming);
  const uint64_t sent = v.setpoints_sent();
  v.Hover();
  EXPECT_EQ(v.setpoints_sent(), sent);
}

TEST(MavlinkVehicle, ReturnAndLandResultsAreReturnedAndStopTheStream) {
  Loopback lb(SimAutopilotConfig{});
  MavlinkVehicle v(lb.url(), FastClimb());
  ASSERT_TRUE(v.Takeoff(5.0));
  const VehicleResult r = v.ReturnToLaunch();
  EXPECT_TRUE(r.ok()) << r.ToString();
  EXPECT_FALSE(v.GetStatus().streaming);
}

TEST(MavlinkVehicle, CommandsWithoutAVehicleSayNoLink) {
  mavlink::UdpLink silent("udp://:0", 1, 1);  // a port where no autopilot answers
  MavlinkVehicle v("udp://127.0.0.1:" + std::to_string(silent.local_port()), FastClimb());
  const VehicleResult r = v.Land();
  EXPECT_EQ(r.code, VehicleResult::kNoLink);
  EXPECT_EQ(r.ToString(), "no_link: NAV_LAND: no vehicle heard yet");
}

// A scripted autopilot on a raw link: heartbeats, and the first COMMAND_LONG
// answered by a list of acks, each sent the given delay after the previous
// one; later copies of the command are only counted.
struct ScriptedAck {
  double delay_s;
  uint8_t result;
};
class ScriptedAutopilot {
 public:
  explicit ScriptedAutopilot(std::vector<ScriptedAck> acks)
      : link_("udp://:0", 1, 1), acks_(std::move(acks)) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~ScriptedAutopilot() {
    stop_ = true;
    thread_.join();
  }
  std::string url() const { return "udp://127.0.0.1:" + std::to_string(link_.local_port()); }
  int commands() const { return commands_; }

 private:
  void Beat() {
    mavlink::Heartbeat hb;
    hb.type = 2;  // quadrotor
    hb.autopilot = mavlink::kMavAutopilotPx4;
    link_.Send(hb);
  }
  void Loop() {
    using Steady = std::chrono::steady_clock;
    std::vector<std::pair<Steady::time_point, mavlink::CommandAck>> due;
    auto next_beat = Steady::now();
    while (!stop_) {
      for (const auto& r : link_.Poll(10)) {
        if (const auto* c = std::get_if<mavlink::CommandLong>(&r.msg)) {
          if (commands_++ > 0) continue;  // answer the first copy only
          auto t = Steady::now();
          for (const ScriptedAck& a : acks_) {
            t += std::chrono::duration_cast<Steady::duration>(
                std::chrono::duration<double>(a.delay_s));
            mavlink::CommandAck ack;
            ack.command = c->command;
            ack.result = a.result;
            due.emplace_back(t, ack);
          }
        }
      }
      const auto now = Steady::now();
      if (link_.has_peer() && now >= next_beat) {
        Beat();
        next_beat = now + std::chrono::milliseconds(200);
      }
      while (!due.empty() && due.front().first <= now) {
        link_.Send(due.front().second);
        due.erase(due.begin());
      }
    }
  }
  mavlink::UdpLink link_;
  std::vector<ScriptedAck> acks_;
  std::atomic<int> commands_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

MavlinkVehicleConfig QuickCommands() {
  MavlinkVehicleConfig c;
  c.command_timeout_s = 0.2;
  return c;
}

TEST(MavlinkVehicle, InProgressExtendsTheWaitWithoutResending) {
  // Progress every 0.15 s for 0.45 s, then accepted: longer than three
  // 0.2 s tries would allow, and a resend would restart the command.
  ScriptedAutopilot ap({{0.0, mavlink::kResultInProgress},
                        {0.15, mavlink::kResultInProgress},
                        {0.15, mavlink::kResultInProgress},
                        {0.15, mavlink::kResultInProgress},
                        {0.15, mavlink::kResultAccepted}});
  MavlinkVehicle v(ap.url(), QuickCommands());
  ASSERT_TRUE(v.WaitConnected(3.0));
  const VehicleResult r = v.Land();
  EXPECT_TRUE(r.ok()) << r.ToString();
  EXPECT_EQ(ap.commands(), 1);
}

TEST(MavlinkVehicle, InProgressThenSilenceIsReportedAsInProgress) {
  ScriptedAutopilot ap({{0.0, mavlink::kResultInProgress}});
  MavlinkVehicle v(ap.url(), QuickCommands());
  ASSERT_TRUE(v.WaitConnected(3.0));
  const VehicleResult r = v.ReturnToLaunch();
  EXPECT_EQ(r.code, VehicleResult::kInProgress) << r.ToString();
  EXPECT_EQ(ap.commands(), 1);
}

TEST(MavlinkVehicle, DeniedAndSilentCommandsAreTyped) {
  ScriptedAutopilot denied({{0.0, mavlink::kResultDenied}});
  MavlinkVehicle v(denied.url(), QuickCommands());
  ASSERT_TRUE(v.WaitConnected(3.0));
  VehicleResult r = v.Land();
  EXPECT_EQ(r.code, VehicleResult::kDenied);
  EXPECT_EQ(r.ToString(), "denied: NAV_LAND denied by the autopilot");

  ScriptedAutopilot silent({});
  MavlinkVehicle w(silent.url(), QuickCommands());
  ASSERT_TRUE(w.WaitConnected(3.0));
  r = w.Land();
  EXPECT_EQ(r.code, VehicleResult::kTimeout) << r.ToString();
  EXPECT_EQ(silent.commands(), 3);  // three tries
}

// The simulated autopilot in lockstep on a raw ground-station link: no
// threads, no sleeps.
class RawGcs {
 public:
  explicit RawGcs(SimAutopilotConfig cfg) : world_(sim::WorldConfig{}, 1) {
    ap_ = std::make_unique<SimAutopilot>(&world_, "udp://:0", cfg);
    gcs_ = std::make_unique<mavlink::UdpLink>("udp://127.0.0.1:" + std::to_string(ap_->port()), 255,
                                              190);
  }
  // Sends `m` and lets the autopilot handle it.
  void Send(const mavlink::Message& m) {
    gcs_->Send(m);
    ap_->Service(1000);
  }
  // Sends COMMAND_LONG and returns its ack's MAV_RESULT (-1 when none came).
  int Command(uint16_t command, float p1, float p2, float p7) {
    mavlink::CommandLong c;
    c.command = command;
    c.param[0] = p1, c.param[1] = p2, c.param[6] = p7;
    c.target_system = 1;
    Send(c);
    for (int i = 0; i < 20; ++i) {
      for (const auto& r : gcs_->Poll(100)) {
        if (const auto* a = std::get_if<mavlink::CommandAck>(&r.msg)) {
          if (a->command == command) return a->result;
        }
      }
    }
    return -1;
  }
  void Climb(float vz) {
    mavlink::SetPositionTargetLocalNed sp;
    sp.vz = vz;
    sp.type_mask = mavlink::kTypeMaskVelocityYawRate;
    sp.coordinate_frame = mavlink::kFrameBodyNed;
    sp.target_system = 1;
    Send(sp);
  }
  SimAutopilot& ap() { return *ap_; }

 private:
  sim::World world_;
  std::unique_ptr<SimAutopilot> ap_;
  std::unique_ptr<mavlink::UdpLink> gcs_;
};

TEST(SimAutopilot, RefusesNonsenseTakeoffAltitudes) {
  RawGcs g(SimAutopilotConfig{});  // PX4, airborne and armed
  for (float bad : {NAN, 1e30f, -500.f, 0.f, 151.f}) {
    EXPECT_EQ(g.Command(mavlink::kCmdNavTakeoff, 0, 0, bad), mavlink::kResultDenied) << bad;
  }
  EXPECT_EQ(g.Command(mavlink::kCmdNavTakeoff, 0, 0, 30.f), mavlink::kResultAccepted);
}

TEST(SimAutopilot, NeverClimbsPastItsCeiling) {
  SimAutopilotConfig cfg;
  cfg.ceiling_m = 25;  // the world starts at 15 m
  RawGcs g(cfg);
  g.Climb(-3);
  ASSERT_EQ(g.Command(mavlink::kCmdDoSetMode, 1, 6, 0), mavlink::kResultAccepted);  // OFFBOARD
  double top = 0;
  for (int i = 0; i < 400; ++i) {  // 20 s of sim time at 3 m/s up
    g.Climb(-3);
    g.ap().Step(0.05);
    top = std::max(top, g.ap().world().drone().altitude());
  }
  EXPECT_GT(top, 24.0);
  EXPECT_LT(top, 25.5);
}

TEST(SimAutopilot, FaultHooksTakeEffectAtTheNextStep) {
  RawGcs g(SimAutopilotConfig{});
  g.Climb(0);
  ASSERT_EQ(g.Command(mavlink::kCmdDoSetMode, 1, 6, 0), mavlink::kResultAccepted);
  ASSERT_TRUE(g.ap().in_control_mode());
  g.ap().SimulatePilotTakeover();
  g.ap().InjectFault([](sim::World* w) { w->mutable_drone().battery = 0.05; });
  EXPECT_TRUE(g.ap().in_control_mode());  // not before the step
  g.ap().Step(0.05);
  EXPECT_FALSE(g.ap().in_control_mode());
  EXPECT_EQ(g.ap().mode(), "AUTO.LOITER");
  EXPECT_NEAR(g.ap().world().drone().battery, 0.05, 1e-3);
}

// A position that stops coming (GPS / EKF lost) must read as no position,
// so the supervisor sees "lost position". The vehicle runs on a manual clock.
TEST(MavlinkVehicle, StalePositionReadsAsNoPosition) {
  mavlink::UdpLink ap("udp://:0", 1, 1);
  ManualClock clock(10);
  MavlinkVehicle v("udp://127.0.0.1:" + std::to_string(ap.local_port()), MavlinkVehicleConfig{},
                   [&clock] { return clock.Now(); });
  ASSERT_FALSE(ap.Poll(3000).empty());  // doac's heartbeat: the peer is known
  mavlink::LocalPositionNed l;
  l.x = 3, l.z = -20;
  ASSERT_TRUE(ap.Send(l));
  ASSERT_TRUE(Eventually([&] { return v.messages_received() > 0; }));
  Telemetry t = v.GetTelemetry();
  ASSERT_TRUE(t.has_local);
  EXPECT_NEAR(t.alt_rel_m, 20, 1e-6);  // no GLOBAL_POSITION_INT: altitude from the local frame
  clock.Advance(0.9);
  EXPECT_TRUE(v.GetTelemetry().has_local);
  clock.Advance(0.2);  // 1.1 s > position_timeout_s
  t = v.GetTelemetry();
  EXPECT_FALSE(t.has_local);
  EXPECT_FALSE(HasLocalPosition(t));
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
