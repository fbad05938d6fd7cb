#include "arsdk/piloting.h"

#include <gtest/gtest.h>

#include <cmath>

namespace doac::arsdk {
namespace {

TEST(ArsdkPiloting, PercentagesFollowTheReportedLimits) {
  PilotingLimits lim;
  lim.max_tilt_deg = 20;
  lim.max_vertical_mps = 2;
  lim.max_rotation_dps = 90;
  Command c;
  c.vertical = -1;                   // climb 1 m/s
  c.yaw_rate = 45.0 * M_PI / 180.0;  // half the max, clockwise
  Pcmd p = PcmdFromCommand(c, lim, kDefaultDragPerS);
  EXPECT_EQ(p.gaz, 50);
  EXPECT_EQ(p.yaw, 50);
  EXPECT_EQ(p.flag, 0);
  // Half the speed reached at full tilt is less than half the tilt (tan is convex).
  const double v_full = 9.80665 * std::tan(20 * M_PI / 180) / kDefaultDragPerS;
  c = Command{};
  c.forward = static_cast<float>(v_full / 2);
  c.lateral = static_cast<float>(-v_full);
  p = PcmdFromCommand(c, lim, kDefaultDragPerS);
  EXPECT_EQ(p.flag, 1);
  EXPECT_EQ(p.roll, -100);
  EXPECT_GT(p.pitch, 50);
  EXPECT_LT(p.pitch, 54);
  // A drone set to a larger max tilt needs a smaller percentage for the same speed.
  PilotingLimits wide = lim;
  wide.max_tilt_deg = 40;
  EXPECT_LT(PcmdFromCommand(c, wide, kDefaultDragPerS).pitch, p.pitch / 2 + 2);
}

TEST(ArsdkPiloting, ClampsAndReportsSaturation) {
  PilotingLimits lim;
  Command c;
  c.forward = 100;  // far beyond max tilt
  c.yaw_rate = -10;
  bool sat = false;
  const Pcmd p = PcmdFromCommand(c, lim, kDefaultDragPerS, &sat);
  EXPECT_TRUE(sat);
  EXPECT_EQ(p.pitch, 100);
  EXPECT_EQ(p.yaw, -100);
  c.forward = NAN;
  EXPECT_EQ(PcmdFromCommand(c, lim, kDefaultDragPerS, &sat).pitch, 0);
  EXPECT_TRUE(sat);
  PcmdFromCommand(Command{}, lim, kDefaultDragPerS, &sat);
  EXPECT_FALSE(sat);
}

TEST(ArsdkPiloting, RoundTripWithinOnePercent) {
  PilotingLimits lim;
  lim.max_tilt_deg = 25;
  lim.max_vertical_mps = 1.5;
  lim.max_rotation_dps = 60;
  for (double v : {-4.0, -1.0, -0.1, 0.3, 2.0, 5.5}) {
    Command c;
    c.forward = static_cast<float>(v);
    c.lateral = static_cast<float>(-v / 2);
    c.vertical = static_cast<float>(v / 5);
    c.yaw_rate = static_cast<float>(v / 10);
    const Command back = CommandFromPcmd(PcmdFromCommand(c, lim, 0.45), lim, 0.45);
    EXPECT_NEAR(back.forward, c.forward, 0.12) << v;
    EXPECT_NEAR(back.lateral, c.lateral, 0.12) << v;
    EXPECT_NEAR(back.vertical, c.vertical, 0.015) << v;
    EXPECT_NEAR(back.yaw_rate, c.yaw_rate, 0.011) << v;
  }
}

TEST(ArsdkPiloting, FlagZeroIgnoresRollAndPitch) {
  Pcmd p;
  p.flag = 0;
  p.pitch = 80;
  p.roll = 80;
  p.gaz = 10;
  const Command c = CommandFromPcmd(p, PilotingLimits{}, kDefaultDragPerS);
  EXPECT_EQ(c.forward, 0);
  EXPECT_EQ(c.lateral, 0);
  EXPECT_FLOAT_EQ(c.vertical, -0.1f);
}

}  // namespace
}  // namespace doac::arsdk
