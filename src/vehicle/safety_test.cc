#include "vehicle/safety.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace doac {
namespace {

// Inputs with every watchdog fresh, mid-band altitude, at home.
SafetyInputs Fresh() {
  SafetyInputs in;
  in.now_s = 10.0;
  in.last_perception_s = 9.9;
  in.last_heartbeat_s = 9.5;
  in.telemetry.alt_rel_m = 30.0;
  in.telemetry.has_local = true;
  in.telemetry.battery_frac = 0.9;
  return in;
}

Command Cmd(float f, float l, float v, float y) {
  Command c;
  c.forward = f;
  c.lateral = l;
  c.vertical = v;
  c.yaw_rate = y;
  return c;
}

TEST(Safety, PassesASafeCommandUnchanged) {
  SafetyLimiter lim{SafetyConfig{}};
  const SafetyResult r = lim.Filter(Cmd(1, -1, 0.5f, 0.2f), Fresh());
  EXPECT_EQ(r.flags, 0u);
  EXPECT_FALSE(r.hover);
  EXPECT_EQ(r.Describe(), "");
  EXPECT_FLOAT_EQ(r.cmd.forward, 1);
  EXPECT_FLOAT_EQ(r.cmd.lateral, -1);
  EXPECT_FLOAT_EQ(r.cmd.vertical, 0.5f);
  EXPECT_FLOAT_EQ(r.cmd.yaw_rate, 0.2f);
}

TEST(Safety, ClampsHorizontalSpeedKeepingDirection) {
  SafetyLimiter lim{SafetyConfig{}};  // 3 m/s
  const SafetyResult r = lim.Filter(Cmd(6, 8, 0, 0), Fresh());
  EXPECT_TRUE(r.flags & kClampSpeed);
  EXPECT_NEAR(std::hypot(r.cmd.forward, r.cmd.lateral), 3.0, 1e-5);
  EXPECT_NEAR(r.cmd.forward / r.cmd.lateral, 6.0 / 8.0, 1e-5);
}

TEST(Safety, ClampsVerticalAndYawBothSigns) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyResult r = lim.Filter(Cmd(0, 0, 4, -2), Fresh());
  EXPECT_TRUE(r.flags & kClampVertical);
  EXPECT_TRUE(r.flags & kClampYaw);
  EXPECT_FLOAT_EQ(r.cmd.vertical, 1.0f);
  EXPECT_FLOAT_EQ(r.cmd.yaw_rate, -0.6f);
  r = lim.Filter(Cmd(0, 0, -4, 2), Fresh());
  EXPECT_FLOAT_EQ(r.cmd.vertical, -1.0f);
  EXPECT_FLOAT_EQ(r.cmd.yaw_rate, 0.6f);
  EXPECT_EQ(r.Describe(), "clamp_vertical|clamp_yaw");
}

TEST(Safety, AltitudeFloorBlocksDescentOnly) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.telemetry.alt_rel_m = 8.0;  // exactly at the floor
  SafetyResult r = lim.Filter(Cmd(0, 0, 0.5f, 0), in);
  EXPECT_TRUE(r.flags & kAltitudeFloor);
  EXPECT_FLOAT_EQ(r.cmd.vertical, 0);
  r = lim.Filter(Cmd(0, 0, -0.5f, 0), in);  // climbing is fine
  EXPECT_FALSE(r.flags & kAltitudeFloor);
  EXPECT_FLOAT_EQ(r.cmd.vertical, -0.5f);
}

TEST(Safety, AltitudeCeilingBlocksClimbOnly) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.telemetry.alt_rel_m = 65.0;
  SafetyResult r = lim.Filter(Cmd(0, 0, -0.5f, 0), in);
  EXPECT_TRUE(r.flags & kAltitudeCeiling);
  EXPECT_FLOAT_EQ(r.cmd.vertical, 0);
  r = lim.Filter(Cmd(0, 0, 0.5f, 0), in);
  EXPECT_FLOAT_EQ(r.cmd.vertical, 0.5f);
}

TEST(Safety, GeofenceKeepsOnlyInwardMotion) {
  SafetyConfig cfg;
  cfg.geofence_radius_m = 100;
  SafetyLimiter lim{cfg};
  SafetyInputs in = Fresh();
  in.telemetry.north_m = 100;  // on the edge, due north of home
  in.telemetry.yaw_rad = 0;    // facing north (outward)
  SafetyResult r = lim.Filter(Cmd(2, 0, 0, 0.3f), in);
  EXPECT_TRUE(r.flags & kGeofence);
  EXPECT_NEAR(r.cmd.forward, 0, 1e-6);
  EXPECT_FLOAT_EQ(r.cmd.yaw_rate, 0.3f);  // turning is still allowed
  // Backwards (inward) passes.
  r = lim.Filter(Cmd(-2, 0, 0, 0), in);
  EXPECT_FALSE(r.flags & kGeofence);
  EXPECT_FLOAT_EQ(r.cmd.forward, -2);
  // Facing east, moving right = south = inward; moving forward = tangential.
  in.telemetry.yaw_rad = M_PI / 2;
  r = lim.Filter(Cmd(1, 1, 0, 0), in);
  EXPECT_TRUE(r.flags & kGeofence);
  EXPECT_NEAR(r.cmd.forward, 0, 1e-6);
  EXPECT_NEAR(r.cmd.lateral, 1, 1e-6);
  // Inside the fence nothing changes.
  in.telemetry.north_m = 50;
  r = lim.Filter(Cmd(1, 1, 0, 0), in);
  EXPECT_FALSE(r.flags & kGeofence);
}

TEST(Safety, StandoffRemovesMotionTowardCloseAnimal) {
  SafetyLimiter lim{SafetyConfig{}};  // 10 m
  SafetyInputs in = Fresh();
  in.animal_range_m = {8};
  in.animal_bearing_rad = {0};  // dead ahead
  SafetyResult r = lim.Filter(Cmd(2, 1, 0, 0), in);
  EXPECT_TRUE(r.flags & kStandoff);
  EXPECT_NEAR(r.cmd.forward, 0, 1e-6);
  EXPECT_NEAR(r.cmd.lateral, 1, 1e-6);  // sideways orbit motion survives
  // Backing away is allowed.
  r = lim.Filter(Cmd(-1, 0, 0, 0), in);
  EXPECT_FALSE(r.flags & kStandoff);
  // A far animal does not restrict.
  in.animal_range_m = {20};
  r = lim.Filter(Cmd(2, 0, 0, 0), in);
  EXPECT_FALSE(r.flags & kStandoff);
  EXPECT_FLOAT_EQ(r.cmd.forward, 2);
  // Animal to the right, 45 degrees: no component toward it remains.
  in.animal_range_m = {5};
  in.animal_bearing_rad = {M_PI / 4};
  r = lim.Filter(Cmd(2, 2, 0, 0), in);
  EXPECT_TRUE(r.flags & kStandoff);
  EXPECT_LE(r.cmd.forward * std::cos(M_PI / 4) + r.cmd.lateral * std::sin(M_PI / 4), 1e-6);
}

TEST(Safety, StandoffWithTwoAnimalsBlocksBoth) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.animal_range_m = {5, 5};
  in.animal_bearing_rad = {0.3, -0.3};
  const SafetyResult r = lim.Filter(Cmd(2, 0, 0, 0), in);
  for (double b : {0.3, -0.3}) {
    EXPECT_LE(r.cmd.forward * std::cos(b) + r.cmd.lateral * std::sin(b), 1e-6);
  }
}

TEST(Safety, StalePerceptionWatchdogHovers) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.last_perception_s = in.now_s - 0.49;
  EXPECT_FALSE(lim.Filter(Cmd(1, 0, 0, 0.1f), in).hover);
  in.last_perception_s = in.now_s - 0.51;
  const SafetyResult r = lim.Filter(Cmd(1, 0, 0, 0.1f), in);
  EXPECT_TRUE(r.hover);
  EXPECT_TRUE(r.cmd.IsZero());
  EXPECT_EQ(r.Describe(), "stale_perception");
}

TEST(Safety, HeartbeatWatchdogHovers) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.last_heartbeat_s = in.now_s - 1.4;
  EXPECT_FALSE(lim.Filter(Cmd(1, 0, 0, 0), in).hover);
  in.last_heartbeat_s = in.now_s - 1.6;
  const SafetyResult r = lim.Filter(Cmd(1, 0, 0, 0), in);
  EXPECT_TRUE(r.hover);
  EXPECT_TRUE(r.cmd.IsZero());
  EXPECT_EQ(r.Describe(), "link_lost");
}

TEST(Safety, AbortHovers) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.abort = true;
  const SafetyResult r = lim.Filter(Cmd(1, 1, 1, 1), in);
  EXPECT_TRUE(r.hover);
  EXPECT_TRUE(r.cmd.IsZero());
  EXPECT_TRUE(r.flags & kAbort);
}

// Battery is handled once, by the FailsafeSupervisor (failsafe_test), not
// by a hover here that would race its return / land.
TEST(Safety, LowBatteryIsTheSupervisorsNotTheLimiters) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.telemetry.battery_frac = 0.1;
  const SafetyResult r = lim.Filter(Cmd(1, 0, 0, 0), in);
  EXPECT_FALSE(r.flags & kBatteryLow);
  EXPECT_FLOAT_EQ(r.cmd.forward, 1);
}

TEST(Safety, NanCommandNeverPasses) {
  SafetyLimiter lim{SafetyConfig{}};
  const SafetyResult r = lim.Filter(Cmd(NAN, 0, 0, 0), Fresh());
  EXPECT_TRUE(r.hover);
  EXPECT_TRUE(r.cmd.IsZero());
  // Logged as what it is, never as an operator abort.
  EXPECT_EQ(r.flags, static_cast<unsigned>(kInvalidCommand));
  EXPECT_EQ(r.Describe(), "invalid_command");
}

TEST(Safety, UnknownAltitudeBlocksVerticalMotionAndSaysSo) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.telemetry.has_local = in.telemetry.has_gps = false;  // alt_rel_m is a default, not a reading
  SafetyResult r = lim.Filter(Cmd(1, 0, -0.5f, 0), in);
  EXPECT_TRUE(r.flags & kNoAltitude);
  EXPECT_FLOAT_EQ(r.cmd.vertical, 0);
  EXPECT_FLOAT_EQ(r.cmd.forward, 1);
  in = Fresh();
  in.telemetry.alt_rel_m = NAN;
  r = lim.Filter(Cmd(0, 0, 0.5f, 0), in);
  EXPECT_NE(r.Describe().find("no_altitude"), std::string::npos);
  EXPECT_FLOAT_EQ(r.cmd.vertical, 0);
}

TEST(Safety, GeofenceWithoutLocalPositionSaysItIsOff) {
  SafetyLimiter lim{SafetyConfig{}};
  SafetyInputs in = Fresh();
  in.telemetry.has_gps = true;
  in.telemetry.has_local = false;
  const SafetyResult r = lim.Filter(Cmd(1, 0, 0, 0), in);
  EXPECT_EQ(r.flags, static_cast<unsigned>(kNoPosition));
  EXPECT_EQ(r.Describe(), "no_position");
  EXPECT_FALSE(r.hover);
}

TEST(SafetyConfig, BatteryCriticalMustNotExceedTheReserve) {
  EXPECT_DOUBLE_EQ(SafetyFromConfig(Json::object()).battery_critical_frac, 0.1);
  EXPECT_THROW(SafetyFromConfig(Json::parse(R"({"safety": {"battery_critical_frac": 0.5}})")),
               Error);
}

TEST(SafetyConfig, ReadsSectionWithDefaults) {
  Json cfg = Json::parse(R"({"safety": {"max_speed_mps": 5, "battery_action": "land"}})");
  const SafetyConfig c = SafetyFromConfig(cfg);
  EXPECT_DOUBLE_EQ(c.max_speed_mps, 5);
  EXPECT_EQ(c.battery_action, "land");
  EXPECT_DOUBLE_EQ(c.max_alt_m, 60);
  EXPECT_DOUBLE_EQ(SafetyFromConfig(Json::object()).heartbeat_timeout_s, 1.5);
}

TEST(SafetyConfig, RejectsBadValuesNamingTheKey) {
  auto expect_error = [](const char* text, const char* key) {
    try {
      SafetyFromConfig(Json::parse(text));
      FAIL() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"safety": {"max_speed_mps": -1}})", "safety.max_speed_mps");
  expect_error(R"({"safety": {"max_speed_mps": "fast"}})", "max_speed_mps");
  expect_error(R"({"safety": {"min_alt_m": 70}})", "safety.max_alt_m");
  expect_error(R"({"safety": {"battery_action": "explode"}})", "safety.battery_action");
  expect_error(R"({"safety": {"battery_reserve_frac": 2}})", "safety.battery_reserve_frac");
}

}  // namespace
}  // namespace doac
