#include "mission/ground_position.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace doac {
namespace {

CameraConfig Cam() {
  CameraConfig c;
  c.width = 3840;
  c.height = 2160;
  c.hfov_deg = 69;
  return c;
}

Telemetry Tel(double alt, double yaw_deg, double pitch_deg) {
  Telemetry t;
  t.has_gps = true;
  t.lat_deg = 0.29;
  t.lon_deg = 36.90;
  t.alt_rel_m = alt;
  t.yaw_rad = yaw_deg * M_PI / 180;
  t.gimbal_pitch_deg = pitch_deg;
  return t;
}

// A box whose bottom centre is the image centre.
Box BottomAtCentre() { return Box{1820, 880, 2020, 1080}; }

TEST(GroundPosition, CentreRayAt45DegreesLandsOneHeightAhead) {
  const auto g = LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), Tel(10, 0, -45), {});
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->north_m, 10.0, 1e-9);
  EXPECT_NEAR(g->east_m, 0.0, 1e-9);
  EXPECT_NEAR(g->range_m, 10.0, 1e-9);
  // 10 m north of the drone: 10 / 6378137 rad of latitude, same longitude.
  EXPECT_NEAR(g->lat_deg, 0.29 + 10.0 / 6378137.0 * 180 / M_PI, 1e-12);
  EXPECT_NEAR(g->lon_deg, 36.90, 1e-12);
  EXPECT_NEAR(LatLonDistanceM(0.29, 36.90, g->lat_deg, g->lon_deg), 10.0, 1e-6);
}

TEST(GroundPosition, HeadingTurnsTheOffset) {
  const auto east = LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), Tel(10, 90, -45), {});
  ASSERT_TRUE(east);
  EXPECT_NEAR(east->north_m, 0.0, 1e-9);
  EXPECT_NEAR(east->east_m, 10.0, 1e-9);
  EXPECT_GT(east->lon_deg, 36.90);
}

TEST(GroundPosition, PixelRightOfCentreIsRightOfTheHeading) {
  // Nadir camera 20 m up: a pixel right of the centre by f * 0.5 lies 10 m
  // to the drone's right (east when heading north).
  const CameraConfig cam = Cam();
  const double f = cam.FocalPx();
  const Box b{static_cast<float>(1920 + 0.5 * f - 50), 980, static_cast<float>(1920 + 0.5 * f + 50),
              1080};
  const auto g = LocateOnGround(b, 3840, 2160, cam, Tel(20, 0, -90), {});
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->east_m, 10.0, 1e-6);
  EXPECT_NEAR(g->north_m, 0.0, 1e-6);
}

TEST(GroundPosition, ScaledFramesUseTheScaledFocalLength) {
  // The same view at half resolution finds the same ground point.
  const Box full{2400, 1300, 2600, 1500};
  const Box half{1200, 650, 1300, 750};
  const auto a = LocateOnGround(full, 3840, 2160, Cam(), Tel(15, 30, -30), {});
  const auto b = LocateOnGround(half, 1920, 1080, Cam(), Tel(15, 30, -30), {});
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->north_m, b->north_m, 1e-6);
  EXPECT_NEAR(a->east_m, b->east_m, 1e-6);
}

TEST(GroundPosition, NoFixWithoutGroundOrGps) {
  // Camera at the horizon: the centre ray never meets the ground.
  EXPECT_FALSE(LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), Tel(10, 0, 0), {}));
  Telemetry no_gps = Tel(10, 0, -45);
  no_gps.has_gps = false;
  EXPECT_FALSE(LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), no_gps, {}));
  EXPECT_FALSE(LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), Tel(0, 0, -45), {}));
}

TEST(GroundPosition, UncertaintyGrowsWithFlatterRaysAndFallsToGpsAtNadir) {
  PositionErrors e;
  e.gps_sigma_m = 2;
  const auto steep = LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), Tel(10, 0, -80), e);
  const auto flat = LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), Tel(10, 0, -20), e);
  ASSERT_TRUE(steep && flat);
  EXPECT_GT(flat->uncertainty_m, steep->uncertainty_m);
  EXPECT_GE(steep->uncertainty_m, 2.0);
  PositionErrors only_gps{};
  only_gps.gps_sigma_m = 1.5;
  only_gps.altitude_sigma_m = only_gps.pitch_sigma_deg = only_gps.heading_sigma_deg = 0;
  only_gps.box_bottom_sigma_frac = 0;
  const auto g = LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), Tel(10, 0, -45), only_gps);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->uncertainty_m, 1.5, 1e-9);
  // The altitude term alone: 1 m higher at 45 degrees moves the point 1 m.
  PositionErrors only_alt = only_gps;
  only_alt.gps_sigma_m = 0;
  only_alt.altitude_sigma_m = 1;
  const auto a = LocateOnGround(BottomAtCentre(), 3840, 2160, Cam(), Tel(10, 0, -45), only_alt);
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->uncertainty_m, 1.0, 1e-9);
}

TEST(GroundPosition, ConfigIsReadAndChecked) {
  const Json cfg = ParseConfigText("mission: {position: {gps_sigma_m: 0.5}}", "test");
  EXPECT_DOUBLE_EQ(PositionErrorsFromConfig(cfg).gps_sigma_m, 0.5);
  EXPECT_THROW(
      PositionErrorsFromConfig(ParseConfigText("mission: {position: {gps_sigma_m: -1}}", "t")),
      Error);
}

}  // namespace
}  // namespace doac
