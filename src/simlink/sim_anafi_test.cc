// doac's AnafiVehicle flying the simulated Anafi over loopback UDP: the
// same code paths as a real drone on Wi-Fi.
#include "simlink/sim_anafi.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <thread>

#include "core/error.h"
#include "sim/scenario.h"
#include "vehicle/anafi_vehicle.h"

namespace doac {
namespace {

using std::chrono::milliseconds;

// Polls `pred` until it holds or `timeout_s` of wall time pass.
bool WaitUntil(const std::function<bool()>& pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return pred();
}

sim::WorldConfig QuietWorld() {
  sim::WorldConfig w = sim::WorldConfigFromConfig(Json::object());
  w.drone.gust_sigma_mps = 0;
  w.herd.clear();
  return w;
}

// A simulated Anafi on loopback, run in real time on its own thread.
class Rig {
 public:
  explicit Rig(bool on_ground, SimAnafiConfig cfg = {}) : world_(QuietWorld(), 3) {
    cfg.bind_host = "127.0.0.1";
    cfg.discovery_port = 0;
    cfg.c2d_port = 0;
    cfg.start_on_ground = on_ground;
    cfg.navdata_hz = 20;
    cfg.position_hz = 5;
    drone_ = std::make_unique<SimAnafi>(&world_, cfg);
    thread_ = std::thread([this] { drone_->Run(stop_, 100); });
  }
  ~Rig() {
    stop_ = true;
    thread_.join();
  }
  SimAnafi& drone() { return *drone_; }
  std::unique_ptr<AnafiVehicle> Connect(AnafiVehicleConfig vc = {}) {
    return std::make_unique<AnafiVehicle>("127.0.0.1", drone_->discovery_port(), vc,
                                          [this] { return drone_->now(); });
  }

 private:
  sim::World world_;
  std::unique_ptr<SimAnafi> drone_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(SimAnafi, HandshakeThenSettingsAndStatesArrive) {
  Rig rig(false);
  auto v = rig.Connect();
  ASSERT_TRUE(v->WaitConnected(5));
  EXPECT_TRUE(rig.drone().connected());
  const arsdk::PilotingLimits lim = v->limits();
  EXPECT_FLOAT_EQ(lim.max_tilt_deg, 20);
  EXPECT_FLOAT_EQ(lim.max_vertical_mps, 2);
  EXPECT_FLOAT_EQ(lim.max_rotation_dps, 60);
  EXPECT_EQ(v->flying_state(), arsdk::kHovering);
  ASSERT_TRUE(WaitUntil([&] { return v->GetTelemetry().has_local; }, 3));
  const Telemetry t = v->GetTelemetry();
  const Telemetry truth = rig.drone().world().GetTelemetry();
  EXPECT_NEAR(t.alt_rel_m, truth.alt_rel_m, 0.5);
  // Local NED is relative to the drone's home, which is the world's origin.
  EXPECT_NEAR(t.north_m, truth.north_m, 1.0);
  EXPECT_NEAR(t.east_m, truth.east_m, 1.0);
  EXPECT_NEAR(t.gimbal_pitch_deg, truth.gimbal_pitch_deg, 0.01);
  EXPECT_NEAR(t.battery_frac, truth.battery_frac, 0.011);
  const VehicleStatus s = v->GetStatus();
  EXPECT_TRUE(s.connected);
  EXPECT_TRUE(s.in_control);
  EXPECT_EQ(s.mode, "hovering");
}

TEST(SimAnafi, ConfiguredSettingsAreAppliedWithinTheDronesBounds) {
  Rig rig(false);
  AnafiVehicleConfig vc;
  vc.max_tilt_deg = 30;
  vc.max_rotation_speed_dps = 500;  // above the drone's maximum: clamped there
  auto v = rig.Connect(vc);
  ASSERT_TRUE(WaitUntil([&] { return v->limits().max_tilt_deg == 30; }, 5));
  ASSERT_TRUE(WaitUntil([&] { return v->limits().max_rotation_dps == 200; }, 5));
  EXPECT_FLOAT_EQ(rig.drone().limits().max_tilt_deg, 30);
}

TEST(SimAnafi, TakesOffFromTheGroundFliesForwardAndLands) {
  SimAnafiConfig fast;
  fast.descent_mps = 2.0;
  fast.climb_mps = 2.0;
  Rig rig(true, fast);
  auto v = rig.Connect();
  ASSERT_TRUE(v->WaitConnected(5));
  EXPECT_EQ(v->flying_state(), arsdk::kLanded);
  EXPECT_FALSE(v->GetStatus().armed);
  ASSERT_TRUE(v->Takeoff(2.0));
  EXPECT_GE(v->GetTelemetry().alt_rel_m, 1.5);
  const double n0 = rig.drone().world().drone().pos.x();
  // North at heading 0: forward flight shows in the drone's own position.
  Command fwd;
  fwd.forward = 2.0f;
  ASSERT_TRUE(WaitUntil(
      [&] {
        v->SendVelocity(fwd);
        return rig.drone().world().drone().pos.x() > n0 + 2.0;
      },
      5));
  EXPECT_EQ(v->flying_state(), arsdk::kFlying);
  EXPECT_GT(rig.drone().pcmd_received(), 10u);
  // The applied velocity is what was asked, up to PCMD's 1 % steps.
  EXPECT_NEAR(rig.drone().applied().forward, 2.0, 0.12);
  ASSERT_TRUE(v->Land());
  ASSERT_TRUE(WaitUntil([&] { return v->flying_state() == arsdk::kLanded; }, 10));
  EXPECT_LT(rig.drone().world().drone().altitude(), 0.7);
}

TEST(SimAnafi, QuietCallerAndDeadLinkGetZeroPcmd) {
  Rig rig(false);
  auto v = rig.Connect();
  ASSERT_TRUE(v->WaitConnected(5));
  Command yaw;
  yaw.yaw_rate = 0.5f;
  v->SendVelocity(yaw);
  ASSERT_TRUE(WaitUntil([&] { return rig.drone().applied().yaw_rate > 0.4f; }, 2));
  // The caller goes quiet: after setpoint_timeout_s the stream is zero.
  ASSERT_TRUE(WaitUntil([&] { return rig.drone().applied().IsZero(); }, 3));
  EXPECT_EQ(v->flying_state(), arsdk::kHovering);
  // The drone's radio dies: the vehicle notices within link_timeout_s.
  v->SendVelocity(yaw);
  rig.drone().set_transmitting(false);
  ASSERT_TRUE(WaitUntil([&] { return !v->GetStatus().connected; }, 4));
  // The caller keeps asking, but with no word from the drone the stream is zero.
  const uint64_t before = rig.drone().pcmd_received();
  ASSERT_TRUE(WaitUntil(
      [&] {
        v->SendVelocity(yaw);
        return rig.drone().pcmd_received() > before + 5;
      },
      2));
  EXPECT_TRUE(rig.drone().applied().IsZero());
}

TEST(SimAnafi, PhotoAndReturnHome) {
  Rig rig(false);
  auto v = rig.Connect();
  ASSERT_TRUE(v->WaitConnected(5));
  v->TriggerCamera();
  ASSERT_TRUE(WaitUntil([&] { return v->photos_saved() == 1; }, 3));
  EXPECT_EQ(rig.drone().photos(), 1);
  ASSERT_TRUE(v->ReturnToLaunch());
  EXPECT_FALSE(v->GetStatus().in_control);
}

// A bare ARSDK controller (no AnafiVehicle): handshake, then moveBy.
TEST(SimAnafi, MoveByFliesTheRelativeMoveAndReportsIt) {
  Rig rig(false);
  arsdk::UdpSocket udp(0, "127.0.0.1");
  arsdk::DiscoveryRequest req;
  req.d2c_port = udp.port();
  const arsdk::DiscoveryReply rep =
      arsdk::Discover("127.0.0.1", rig.drone().discovery_port(), req, 5);
  udp.SetPeer("127.0.0.1", rep.c2d_port);
  arsdk::Endpoint ctl(arsdk::Role::kController, arsdk::EndpointConfig{},
                      [&](const std::vector<uint8_t>& d) { udp.Send(d); });
  const Eigen::Vector3d p0 = rig.drone().world().drone().pos;
  const double yaw0 = rig.drone().world().drone().yaw;
  const uint64_t t = ctl.Send(arsdk::MoveBy{3.0f, 0.0f, -1.0f, 0.5f}, MonotonicSeconds());
  std::optional<arsdk::MoveByEnd> end;
  ASSERT_TRUE(WaitUntil(
      [&] {
        for (const auto& d : udp.Receive(0)) {
          for (const auto& m : ctl.Receive(d.bytes.data(), d.bytes.size(), MonotonicSeconds())) {
            if (auto* e = std::get_if<arsdk::MoveByEnd>(&m)) end = *e;
          }
        }
        ctl.Tick(MonotonicSeconds());
        return end.has_value();
      },
      10));
  EXPECT_EQ(ctl.State(t), arsdk::SendState::kAcknowledged);
  EXPECT_EQ(end->error, arsdk::kMoveOk);
  EXPECT_NEAR(end->dx, 3.0, 0.15);
  EXPECT_NEAR(end->dz, -1.0, 0.15);
  EXPECT_NEAR(end->dpsi, 0.5, 0.03);
  const sim::DroneState& d = rig.drone().world().drone();
  const Eigen::Vector3d fwd(std::cos(yaw0), std::sin(yaw0), 0);
  EXPECT_NEAR((d.pos - p0).dot(fwd), 3.0, 0.3);  // forward along the heading at the start
  EXPECT_NEAR(d.altitude() - (-p0.z()), 1.0, 0.3);
}

TEST(OpenAnafiVehicle, RejectsMalformedUrlsAndAbsentDrones) {
  const Json cfg = {{"vehicle", {{"anafi", {{"connect_timeout_s", 0.5}}}}}};
  EXPECT_THROW(OpenAnafiVehicle("anafi:", cfg), Error);
  EXPECT_THROW(OpenAnafiVehicle("anafi:127.0.0.1:notaport", cfg), Error);
  int port;
  {
    arsdk::DiscoveryServer s("127.0.0.1", 0, 1);
    port = s.port();
  }
  EXPECT_THROW(OpenAnafiVehicle("anafi:127.0.0.1:" + std::to_string(port), cfg), Error);
  EXPECT_THROW(AnafiVehicleFromConfig({{"vehicle", {{"anafi", {{"pcmd_hz", 5}}}}}}), Error);
}

}  // namespace
}  // namespace doac
