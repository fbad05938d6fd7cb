// WildbridgeVehicle against the simulator as the WildBridge app
// (simlink/sim_wildbridge.h) on loopback sockets, paced in real time.
#include "vehicle/wildbridge_vehicle.h"

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "core/error.h"
#include "simlink/sim_wildbridge.h"
#include "vehicle/failsafe.h"
#include "vehicle/flight_guard.h"
#include "vehicle/safety.h"
#include "wildbridge/http.h"
#include "wildbridge/net.h"

namespace doac {
namespace {
namespace wb = wildbridge;

// Polls `pred` until it holds or `timeout_s` passes (no fixed sleeps).
template <class Pred>
bool Eventually(Pred pred, double timeout_s) {
  const double end = wb::Monotonic() + timeout_s;
  while (wb::Monotonic() < end) {
    if (pred()) return true;
    wb::WaitReadable(-1, 5);
  }
  return pred();
}

class App {
 public:
  explicit App(bool on_ground = false, wb::AppBuild build = wb::AppBuild::kMay2026)
      : world_(sim::WorldConfig{}, 1) {
    SimWildbridgeConfig c;
    c.bind_host = "127.0.0.1";
    c.http_port = 0;
    c.telemetry_port = 0;
    c.discovery_port = -1;
    c.start_on_ground = on_ground;
    c.build = build;
    app_ = std::make_unique<SimWildbridge>(&world_, c);
    thread_ = std::thread([this] { app_->Run(stop_, 50); });
  }
  ~App() {
    stop_ = true;
    thread_.join();
  }
  SimWildbridge& operator*() { return *app_; }
  SimWildbridge* operator->() { return app_.get(); }
  std::unique_ptr<WildbridgeVehicle> Connect(WildbridgeVehicleConfig cfg = {}) {
    cfg.connect_timeout_s = 3;
    cfg.command_timeout_s = 3;
    return std::make_unique<WildbridgeVehicle>("127.0.0.1", app_->http_port(), cfg);
  }
  const sim::World& world() const { return world_; }

 private:
  sim::World world_;
  std::unique_ptr<SimWildbridge> app_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(WildbridgeVehicle, EngagesStreamsSticksAndZeroesThemWhenTheSetpointGoesStale) {
  App app;
  auto v = app.Connect();
  EXPECT_EQ(v->app().build, wb::AppBuild::kMay2026);
  ASSERT_TRUE(v->Engage()) << "engage";
  EXPECT_TRUE(v->GetStatus().in_control);
  EXPECT_EQ(app->flight_mode(), "VIRTUAL_STICK");
  Command c;
  c.forward = 2.5f;
  c.vertical = -1.5f;
  v->SendVelocity(c);
  ASSERT_TRUE(Eventually([&] { return app->latched().right_y > 0.49; }, 2));
  EXPECT_NEAR(app->latched().left_y, 0.5, 1e-3);  // climb: throttle up
  // No new setpoint for setpoint_timeout_s: the stream itself sends zero.
  ASSERT_TRUE(Eventually([&] { return app->latched().IsZero(); }, 2));
  const Telemetry t = v->GetTelemetry();
  EXPECT_TRUE(t.has_gps);
  EXPECT_TRUE(t.has_local);
  EXPECT_TRUE(std::isnan(t.alt_abs_m));
  EXPECT_NEAR(t.alt_rel_m, app.world().drone().altitude(), 0.5);
  EXPECT_NEAR(t.north_m, app.world().drone().pos.x(), 0.5);
}

TEST(WildbridgeVehicle, TheEndOfTheObjectLeavesAZeroStick) {
  App app;
  auto v = app.Connect();
  ASSERT_TRUE(v->Engage());
  Command c;
  c.lateral = 1;
  for (int i = 0; i < 3; ++i) v->SendVelocity(c);
  ASSERT_TRUE(Eventually([&] { return !app->latched().IsZero(); }, 2));
  v.reset();
  EXPECT_TRUE(app->latched().IsZero());
}

TEST(WildbridgeVehicle, TakeoffFromTheGroundIsConfirmedFromTelemetry) {
  App app(/*on_ground=*/true);
  auto v = app.Connect();
  EXPECT_FALSE(v->GetStatus().armed && v->GetTelemetry().alt_rel_m > 1);
  const VehicleResult r = v->Takeoff(4);
  ASSERT_TRUE(r) << r.ToString();
  EXPECT_GT(v->GetTelemetry().alt_rel_m, 3.4);
  EXPECT_EQ(app->flight_mode(), "VIRTUAL_STICK");
  EXPECT_TRUE(v->GetStatus().armed);
  ASSERT_TRUE(v->Land());
  EXPECT_EQ(v->GetStatus().mode, "AUTO_LANDING");
  EXPECT_TRUE(app->latched().IsZero());
}

TEST(WildbridgeVehicle, ReturnHomeIsConfirmedFromTelemetry) {
  App app;
  auto v = app.Connect();
  ASSERT_TRUE(v->Engage());
  const VehicleResult r = v->ReturnToLaunch();
  ASSERT_TRUE(r) << r.ToString();
  EXPECT_EQ(app->flight_mode(), "GO_HOME");
  EXPECT_FALSE(v->GetStatus().in_control);
}

TEST(WildbridgeVehicle, ManualOverrideIsPilotTakeover) {
  App app;
  auto v = app.Connect();
  ASSERT_TRUE(v->Engage());
  app->set_manual_override(true);
  ASSERT_TRUE(Eventually([&] { return !v->GetStatus().in_control; }, 2));
  ASSERT_TRUE(Eventually(
      [&] { return v->GetStatus().mode.find("MANUAL_OVERRIDE") != std::string::npos; }, 2));
  const VehicleResult again = v->Engage();
  EXPECT_EQ(again.code, VehicleResult::kDenied);
  EXPECT_NE(again.message.find("manual override"), std::string::npos) << again.message;
}

TEST(WildbridgeVehicle, ABuildWithoutTheRouteIsRefusedNamingIt) {
  App app(false, wb::AppBuild::kJan2026);
  auto v = app.Connect();
  EXPECT_EQ(v->app().build, wb::AppBuild::kJan2026);
  EXPECT_TRUE(v->client().routes().manual_override.empty());
  const wb::CommandResult r = v->client().Post("/send/gotoWPwithPIDtuning");
  EXPECT_EQ(r.code, wb::CommandResult::kNotFound);
  ASSERT_TRUE(v->Engage());  // the rest works
}

TEST(WildbridgeVehicle, StaleTelemetryIsALostHeartbeatNotAFreshOne) {
  App app;
  WildbridgeVehicleConfig cfg;
  cfg.link_timeout_s = 0.5;
  auto v = app.Connect(cfg);
  ASSERT_TRUE(v->Engage());
  app->set_frozen(true);  // the app repeats its last line for ever
  const uint64_t lines = v->telemetry_stats().lines;
  ASSERT_TRUE(Eventually([&] { return !v->GetStatus().connected; }, 3));
  EXPECT_GT(v->telemetry_stats().lines, lines + 10);  // lines kept coming, all repeats
  app->set_frozen(false);
  ASSERT_TRUE(Eventually([&] { return v->GetStatus().connected; }, 3));
}

TEST(WildbridgeVehicle, BadTelemetryLinesAreRefusedAndTheStreamGoesOn) {
  App app;
  auto v = app.Connect();
  ASSERT_TRUE(Eventually([&] { return v->GetStatus().connected; }, 3));
  app->InjectTelemetryLine("this is not json\n");
  ASSERT_TRUE(Eventually([&] { return v->telemetry_stats().bad >= 1; }, 3));
  EXPECT_NE(v->telemetry_error().find("not JSON"), std::string::npos) << v->telemetry_error();
  std::string big(10 * 1024 * 1024, 'x');
  big += "\n";
  app->InjectTelemetryLine(big);
  ASSERT_TRUE(Eventually([&] { return v->telemetry_stats().too_long == 1; }, 5));
  const uint64_t distinct = v->telemetry_stats().distinct;
  ASSERT_TRUE(Eventually([&] { return v->telemetry_stats().distinct > distinct; }, 3));
  EXPECT_TRUE(v->GetStatus().connected);
  EXPECT_TRUE(v->GetTelemetry().has_gps);
}

TEST(WildbridgeVehicle, AHostThatIsNotWildbridgeIsOneLine) {
  // An HTTP server that answers something else.
  wb::Fd l = wb::ListenTcp("127.0.0.1", 0);
  const int port = wb::LocalPort(l.get());
  std::atomic<bool> stop{false};
  std::thread t([&] {
    while (!stop) {
      if (!wb::WaitReadable(l.get(), 20)) continue;
      wb::Fd c(::accept(l.get(), nullptr, nullptr));
      wb::AppRequest req;
      if (wb::ReadAppRequest(c.get(), stop, &req) == wb::AppRead::kRequest) {
        wb::SendAll(c.get(), "HTTP/1.1 404 Not Found\r\nContent-Length: 9\r\n\r\nnot here\n",
                    wb::Monotonic() + 1);
      }
    }
  });
  try {
    WildbridgeVehicle v("127.0.0.1", port, WildbridgeVehicleConfig{});
    ADD_FAILURE() << "connected to a host that is not WildBridge";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("not a WildBridge app"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  stop = true;
  t.join();
}

TEST(WildbridgeVehicle, ConfigKeysAreChecked) {
  Json cfg = Json::object();
  cfg["vehicle"]["wildbridge"]["stick_hz"] = 100;
  EXPECT_THROW(WildbridgeVehicleFromConfig(cfg), Error);
  cfg["vehicle"]["wildbridge"]["stick_hz"] = 20;
  cfg["vehicle"]["wildbridge"]["guardian_action"] = "land";
  EXPECT_THROW(WildbridgeVehicleFromConfig(cfg), Error);
  cfg["vehicle"]["wildbridge"]["guardian_action"] = "return";
  EXPECT_EQ(WildbridgeVehicleFromConfig(cfg).guardian_action, wb::SafeAction::kReturn);
  EXPECT_THROW(ResolveWildbridgeUrl("wildbridge:", WildbridgeVehicleConfig{}), Error);
  EXPECT_THROW(ResolveWildbridgeUrl("wildbridge:h:99999", WildbridgeVehicleConfig{}), Error);
  EXPECT_EQ(ResolveWildbridgeUrl("wildbridge:10.0.0.5", WildbridgeVehicleConfig{}).port, 8080);
}

// ---- The fault matrix: each fault with the supervisor and guard doac flies
// with, timed from injection to the failsafe's action and to a zero stick
// latched in the app. The numbers go to stdout (docs/flight.md).

struct FaultTiming {
  double to_action_s = -1;  // injection to the supervisor's decision
  double to_zero_s = -1;    // injection to a zero stick latched in the app
  FailsafeDecision decision;
};

FaultTiming RunFault(App* app, WildbridgeVehicle* v, const std::function<void()>& inject,
                     bool want_zero = true) {
  const double heartbeat_timeout_s = 1.5;
  SafetyConfig sc;
  sc.heartbeat_timeout_s = heartbeat_timeout_s;
  FailsafeSupervisor sup(FailsafeFromSafety(sc));
  FlightGuard guard(v, &sup);
  Command fwd;
  fwd.forward = 2;
  FaultTiming ft;
  double t_inject = -1;
  const double t0 = wb::Monotonic();
  while (wb::Monotonic() - t0 < 8) {
    const double now = wb::Monotonic();
    if (t_inject < 0 && now - t0 > 1.0) {
      inject();
      t_inject = wb::Monotonic();
    }
    LoopState loop;
    loop.now_s = v->Now();
    loop.watch_perception = false;
    loop.watch_video = false;
    const FailsafeDecision d = guard.Check(loop);
    if (guard.Enforce(d, loop.now_s)) v->SendVelocity(fwd);
    if (t_inject > 0 && ft.to_action_s < 0 &&
        (d.action != FailsafeAction::kContinue || !d.may_command)) {
      ft.to_action_s = wb::Monotonic() - t_inject;
      ft.decision = d;
    }
    if (t_inject > 0 && ft.to_zero_s < 0 && (*app)->latched().IsZero()) {
      ft.to_zero_s = wb::Monotonic() - t_inject;
    }
    if (ft.to_action_s >= 0 && (ft.to_zero_s >= 0 || !want_zero)) break;
    wb::WaitReadable(-1, 33);  // the control period
  }
  return ft;
}

void Report(const char* row, const FaultTiming& ft) {
  std::printf("fault-matrix %s: action %s after %.2f s, zero stick after %.2f s\n", row,
              ft.decision.Describe().c_str(), ft.to_action_s, ft.to_zero_s);
  ::testing::Test::RecordProperty(std::string(row) + "_action_s", std::to_string(ft.to_action_s));
}

TEST(WildbridgeFaults, StaleTelemetryHolds) {
  App app;
  auto v = app.Connect();
  ASSERT_TRUE(v->Engage());
  const FaultTiming ft = RunFault(&app, v.get(), [&] { app->set_frozen(true); });
  Report("stale_telemetry", ft);
  EXPECT_TRUE(ft.decision.Active(FailsafeCondition::kLostHeartbeat));
  EXPECT_EQ(ft.decision.action, FailsafeAction::kHold);
  EXPECT_GT(ft.to_action_s, 1.4);
  EXPECT_LT(ft.to_action_s, 2.0);
  EXPECT_GE(ft.to_zero_s, 0);
}

TEST(WildbridgeFaults, LostTelemetryConnectionHolds) {
  App app;
  auto v = app.Connect();
  ASSERT_TRUE(v->Engage());
  const FaultTiming ft = RunFault(&app, v.get(), [&] { app->set_telemetry_accepting(false); });
  Report("lost_telemetry_connection", ft);
  EXPECT_TRUE(ft.decision.Active(FailsafeCondition::kLostHeartbeat));
  EXPECT_LT(ft.to_action_s, 2.0);
  EXPECT_GE(ft.to_zero_s, 0);
}

TEST(WildbridgeFaults, HttpServerNotAnsweringHolds) {
  App app;
  WildbridgeVehicleConfig cfg;
  cfg.http_timeout_s = 0.3;
  auto v = app.Connect(cfg);
  ASSERT_TRUE(v->Engage());
  const FaultTiming ft = RunFault(&app, v.get(), [&] { app->set_http_answering(false); });
  Report("http_not_answering", ft);
  EXPECT_TRUE(ft.decision.Active(FailsafeCondition::kLostHeartbeat));
  EXPECT_LT(ft.to_action_s, 2.0);
  // The app took the last stick and answers nothing more: it keeps flying it
  // (no watchdog) until the server answers again or the pilot takes over.
  EXPECT_LT(ft.to_zero_s, 0);
  EXPECT_FALSE(app->latched().IsZero());
  app->set_http_answering(true);
  ASSERT_TRUE(Eventually([&] { return app->latched().IsZero(); }, 3));
}

TEST(WildbridgeFaults, PilotTakeoverYields) {
  App app;
  auto v = app.Connect();
  ASSERT_TRUE(v->Engage());
  // The app turns virtual sticks off itself: the sticks no longer fly.
  const FaultTiming ft = RunFault(
      &app, v.get(), [&] { app->set_manual_override(true); }, /*want_zero=*/false);
  EXPECT_FALSE(app->virtual_stick());
  Report("pilot_takeover", ft);
  EXPECT_FALSE(ft.decision.may_command);
  EXPECT_TRUE(ft.decision.Active(FailsafeCondition::kPilotTakeover));
  EXPECT_LT(ft.to_action_s, 0.5);
}

TEST(WildbridgeFaults, UnknownCommandForTheBuildIsRefusedAndTheDroneHovers) {
  App app(false, wb::AppBuild::kSafety);
  auto v = app.Connect();
  ASSERT_TRUE(v->Engage());
  const double t0 = wb::Monotonic();
  // The may2026 waypoint route, sent to the safety build.
  const wb::CommandResult r = v->client().Post("/send/gotoWPwithPID", "0,0,10,0,3");
  std::printf("fault-matrix unknown_command: %s \"%s\" after %.3f s\n", r.CodeName(),
              r.text.c_str(), wb::Monotonic() - t0);
  EXPECT_EQ(r.code, wb::CommandResult::kNotFound);
  v->Hover();
  ASSERT_TRUE(Eventually([&] { return app->latched().IsZero(); }, 1));
  EXPECT_EQ(app->flight_mode(), "VIRTUAL_STICK");
}

TEST(WildbridgeFaults, ARefusedSafetyTokenIsDeniedOneLine) {
  App app(false, wb::AppBuild::kSafety);
  WildbridgeVehicleConfig cfg;
  cfg.safety_token = "97";  // not the app's
  auto v = app.Connect(cfg);
  // Another computer holds the safety authority.
  wb::ClientConfig sc;
  sc.host = "127.0.0.1";
  sc.http_port = app->http_port();
  sc.safety_token = "98";
  ASSERT_EQ(wb::Client(sc).Post("/send/abortMission").code, wb::CommandResult::kDispatched);
  const VehicleResult r = v->Engage();
  EXPECT_FALSE(r);
  EXPECT_NE(r.message.find("REJECTED: Safety Computer is in control"), std::string::npos)
      << r.message;
  EXPECT_EQ(r.message.find('\n'), std::string::npos);
  EXPECT_TRUE(app->latched().IsZero());
}

}  // namespace
}  // namespace doac
