#include "simlink/sim_wildbridge.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "core/config.h"
#include "core/geo.h"
#include "wildbridge/client.h"
#include "wildbridge/discovery.h"
#include "wildbridge/http.h"
#include "wildbridge/net.h"

namespace doac {
namespace {
namespace wb = wildbridge;

SimWildbridgeConfig LoopbackConfig(wb::AppBuild build = wb::AppBuild::kMay2026) {
  SimWildbridgeConfig c;
  c.bind_host = "127.0.0.1";
  c.http_port = 0;
  c.telemetry_port = 0;
  c.discovery_port = 0;
  c.build = build;
  return c;
}

wb::Client ClientFor(const SimWildbridge& app, const std::string& token = "") {
  wb::ClientConfig cc;
  cc.host = "127.0.0.1";
  cc.http_port = app.http_port();
  cc.timeout_s = 2;
  cc.safety_token = token;
  return wb::Client(cc);
}

// Reads raw bytes from one request until the app closes the socket.
std::string RawExchange(int port, const std::string& request) {
  wb::Fd fd = wb::ConnectTcp("127.0.0.1", port, 2);
  EXPECT_TRUE(wb::SendAll(fd.get(), request, wb::Monotonic() + 2));
  std::string out;
  char buf[4096];
  for (;;) {
    const long n = wb::ReadSome(fd.get(), buf, sizeof(buf), wb::Monotonic() + 2);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  return out;
}

TEST(SimWildbridge, RepliesAsTheAppDoes) {
  sim::World world(sim::WorldConfig{}, 1);
  SimWildbridge app(&world, LoopbackConfig());
  // LF-only header lines, the app's headers, the socket closed after the reply.
  const std::string raw =
      RawExchange(app.http_port(), "POST /send/nothing HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(raw.find("\r"), std::string::npos);
  EXPECT_EQ(raw.rfind("HTTP/1.1 200 OK\nContent-Type: text/plain\nContent-Length: 24\n", 0), 0u)
      << raw;
  EXPECT_NE(raw.find("\n\nNot Found: /send/nothing"), std::string::npos) << raw;
  const wb::Client c = ClientFor(app);
  EXPECT_EQ(c.Post("/send/stick", "a,0,0,0").text,
            "Error processing request: For input string: \"a\"");
  EXPECT_EQ(c.Post("/send/gotoWPwithPID", "1,2,3").text,
            "Invalid input. Expected format: lat,lon,alt,yaw,maxSpeed");
  EXPECT_EQ(c.Post("/get/isManualOverrideActive").text, "false");
  const wb::HttpResult get =
      wb::HttpRequest("127.0.0.1", app.http_port(), "GET", "/config?x=1", "", {}, 2);
  EXPECT_EQ(get.reply.body, wb::text::kGetHelp);  // only exactly /config
  const wb::HttpResult cfg =
      wb::HttpRequest("127.0.0.1", app.http_port(), "GET", "/config", "", {}, 2);
  const Json j = Json::parse(cfg.reply.body);
  EXPECT_EQ(j["droneName"], "drone_1");
  EXPECT_EQ(j["telemetryPort"], app.telemetry_port());
  EXPECT_EQ(j["videoMode"], "whip");
}

TEST(SimWildbridge, TheLastStickPersistsWithNoWatchdog) {
  sim::World world(sim::WorldConfig{}, 1);
  SimWildbridge app(&world, LoopbackConfig());
  const wb::Client c = ClientFor(app);
  ASSERT_EQ(c.Post("/send/enableVirtualStick").text, "Received: enableVirtualStick");
  wb::Sticks fwd;
  fwd.right_y = 0.5;  // 2.5 m/s forward at the default scale
  EXPECT_EQ(c.Stick(fwd).text, "Received: leftX: 0.0, leftY: 0.0, rightX: 0.0, rightY: 0.5");
  for (int i = 0; i < 500; ++i) app.Step(0.02);  // 10 s and no stick since
  EXPECT_NEAR(world.drone().vel.norm(), 2.5, 0.5);
  EXPECT_DOUBLE_EQ(app.latched().right_y, 0.5);
  EXPECT_EQ(app.flight_mode(), "VIRTUAL_STICK");
  // Only an abort (or another stick) stops it.
  EXPECT_EQ(c.Post("/send/abortMission").text, "Received: abortMission");
  EXPECT_TRUE(app.latched().IsZero());
  EXPECT_EQ(app.flight_mode(), "GPS");
}

TEST(SimWildbridge, TelemetryRepeatsTheCachedLineAndIsEmptyWithoutAircraft) {
  sim::World world(sim::WorldConfig{}, 1);
  SimWildbridgeConfig cfg = LoopbackConfig();
  cfg.aircraft_connected = false;
  SimWildbridge app(&world, cfg);
  wb::Fd fd = wb::ConnectTcp("127.0.0.1", app.telemetry_port(), 2);
  wb::LineSplitter split(1 << 20);
  std::vector<std::string> lines;
  char buf[8192];
  const double deadline = wb::Monotonic() + 5;
  auto read_until = [&](size_t n) {
    while (lines.size() < n && wb::Monotonic() < deadline) {
      const long got = wb::ReadSome(fd.get(), buf, sizeof(buf), deadline);
      if (got <= 0) break;
      split.Feed(
          buf, static_cast<size_t>(got), [&](std::string_view l) { lines.emplace_back(l); }, [] {});
    }
  };
  read_until(3);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0], "{}");
  app.set_aircraft_connected(true);
  lines.clear();
  read_until(20);
  ASSERT_GE(lines.size(), 20u);
  EXPECT_EQ(lines[18], lines[19]);  // the world did not move: the same line again
  wb::TelemetryRecord r;
  std::string err;
  ASSERT_TRUE(wb::ParseTelemetryLine(lines[19], &r, &err)) << err;
  ASSERT_TRUE(r.HasPosition());
  EXPECT_NEAR(*r.alt_m, world.drone().altitude(), 1e-3);
  EXPECT_EQ(*r.flight_mode, "GPS");
  EXPECT_FALSE(*r.manual_override);
}

TEST(SimWildbridge, AnswersDiscovery) {
  sim::World world(sim::WorldConfig{}, 1);
  SimWildbridge app(&world, LoopbackConfig());
  const wb::DiscoveryReply r = wb::Discover("127.0.0.1", app.discovery_port(), 2);
  EXPECT_EQ(r.ip, "127.0.0.1");
  EXPECT_EQ(r.drone_name, "drone_1");
}

TEST(SimWildbridge, ManualOverrideRejectsAutonomyUntilDeactivated) {
  sim::World world(sim::WorldConfig{}, 1);
  SimWildbridge app(&world, LoopbackConfig());
  const wb::Client c = ClientFor(app);
  c.Post("/send/enableVirtualStick");
  app.set_manual_override(true);
  EXPECT_FALSE(app.virtual_stick());
  EXPECT_EQ(c.Stick(wb::Sticks{}).text, wb::text::kManualOverrideRejected);
  EXPECT_EQ(c.Post("/get/isManualOverrideActive").text, "true");
  EXPECT_EQ(c.Post("/send/land").text, wb::text::kLand);  // not gated
  EXPECT_EQ(c.Post("/send/deactivateManualOverride").text, wb::text::kDeactivated);
  EXPECT_EQ(c.Post("/send/enableVirtualStick").text, "Received: enableVirtualStick");
}

TEST(SimWildbridge, SafetyBuildArbitratesByToken) {
  sim::World world(sim::WorldConfig{}, 1);
  SimWildbridge app(&world, LoopbackConfig(wb::AppBuild::kSafety));
  const wb::Client pilot = ClientFor(app), safety = ClientFor(app, "98"),
                   wrong = ClientFor(app, "97");
  EXPECT_EQ(pilot.Post("/releaseSafetyControl").text, wb::text::kReleaseRejected);
  EXPECT_EQ(pilot.Stick(wb::Sticks{}).code, wb::CommandResult::kDispatched);
  EXPECT_EQ(safety.Stick(wb::Sticks{}).code, wb::CommandResult::kDispatched);
  EXPECT_TRUE(app.safety_authority());
  EXPECT_EQ(pilot.Stick(wb::Sticks{}).text, wb::text::kSafetyRejected);
  EXPECT_EQ(wrong.Stick(wb::Sticks{}).text, wb::text::kSafetyRejected);  // a refused token
  EXPECT_EQ(safety.Post("/releaseSafetyControl").text, wb::text::kReleased);
  EXPECT_EQ(pilot.Stick(wb::Sticks{}).code, wb::CommandResult::kDispatched);
  EXPECT_EQ(pilot.Post("/send/gotoWPwithPID", "1,2,3,4,5").code, wb::CommandResult::kNotFound);
}

TEST(SimWildbridge, ProbeTellsTheBuildsApart) {
  for (wb::AppBuild b : {wb::AppBuild::kJan2026, wb::AppBuild::kMay2026, wb::AppBuild::kSafety}) {
    sim::World world(sim::WorldConfig{}, 1);
    SimWildbridge app(&world, LoopbackConfig(b));
    wb::Client c = ClientFor(app);
    const wb::AppInfo info = c.Probe();
    EXPECT_EQ(info.build, b) << wb::AppBuildName(b);
    EXPECT_EQ(info.telemetry_port, app.telemetry_port());
    EXPECT_FALSE(app.safety_authority());  // the probe took nothing
  }
}

TEST(SimWildbridge, ARequestLineOfTwoPartsGetsNoReplyAndOthersAreStillServed) {
  sim::World world(sim::WorldConfig{}, 1);
  SimWildbridge app(&world, LoopbackConfig());
  wb::Fd silent = wb::ConnectTcp("127.0.0.1", app.http_port(), 2);
  ASSERT_TRUE(wb::SendAll(silent.get(), "GET /config\n\n", wb::Monotonic() + 1));
  char b;
  EXPECT_EQ(wb::ReadSome(silent.get(), &b, 1, wb::Monotonic() + 0.3), -1);  // nothing, not closed
  EXPECT_EQ(ClientFor(app).Post("/send/takeoff").text, wb::text::kTakeoff);
}

TEST(SimWildbridge, TakeoffLandAndPidWaypointLoop) {
  sim::WorldConfig wc;
  sim::World world(wc, 1);
  SimWildbridgeConfig cfg = LoopbackConfig();
  cfg.start_on_ground = true;
  SimWildbridge app(&world, cfg);
  const wb::Client c = ClientFor(app);
  EXPECT_EQ(c.Post("/send/takeoff").text, wb::text::kTakeoff);
  app.Step(0.02);
  EXPECT_EQ(app.flight_mode(), "AUTO_TAKE_OFF");
  for (int i = 0; i < 200 && app.flight_mode() == "AUTO_TAKE_OFF"; ++i) app.Step(0.02);
  EXPECT_EQ(app.flight_mode(), "GPS");
  EXPECT_NEAR(world.drone().altitude(), cfg.takeoff_alt_m, 0.2);
  // 20 m north, 10 m up, by the app's own 10 Hz loop.
  double lat = 0, lon = 0;
  sim::LocalToGps(wc.origin, 20, 0, &lat, &lon);
  char body[128];
  std::snprintf(body, sizeof(body), "%.9f,%.9f,10,0,3", lat, lon);
  EXPECT_EQ(c.Post("/send/gotoWPwithPID", body).code, wb::CommandResult::kDispatched);
  for (int i = 0; i < 3000 && app.virtual_stick(); ++i) app.Step(0.02);
  EXPECT_FALSE(app.virtual_stick());  // disabled on arrival
  EXPECT_NEAR(world.drone().pos.x(), 20, 1.6);
  EXPECT_NEAR(world.drone().altitude(), 10, 0.6);
  EXPECT_EQ(c.Post("/send/land").text, wb::text::kLand);
  for (int i = 0; i < 1000 && app.flight_mode() != "GPS"; ++i) app.Step(0.02);
  EXPECT_LT(world.drone().altitude(), 0.61);
}

}  // namespace
}  // namespace doac
