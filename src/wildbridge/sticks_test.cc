#include "wildbridge/sticks.h"

#include <gtest/gtest.h>

#include <cmath>

namespace doac::wildbridge {
namespace {

TEST(Sticks, Mode2MappingAndBack) {
  StickScale scale;  // 5 m/s, 3 m/s, 60 deg/s
  Command c;
  c.forward = 2.5f;
  c.lateral = -1.0f;
  c.vertical = -1.5f;  // climb
  c.yaw_rate = static_cast<float>(30 * M_PI / 180);
  bool sat = true;
  const Sticks s = SticksFromCommand(c, scale, &sat);
  EXPECT_FALSE(sat);
  EXPECT_NEAR(s.right_y, 0.5, 1e-6);
  EXPECT_NEAR(s.right_x, -0.2, 1e-6);
  EXPECT_NEAR(s.left_y, 0.5, 1e-6);
  EXPECT_NEAR(s.left_x, 0.5, 1e-6);
  const Command back = CommandFromSticks(s, scale);
  EXPECT_NEAR(back.forward, c.forward, 1e-5);
  EXPECT_NEAR(back.vertical, c.vertical, 1e-5);
  EXPECT_NEAR(back.yaw_rate, c.yaw_rate, 1e-5);
  EXPECT_EQ(s.Body(), "0.5000,0.5000,-0.2000,0.5000");
}

TEST(Sticks, ClampsToTheLimitAndSaysSo) {
  StickScale scale;
  scale.limit = 0.3;
  Command c;
  c.forward = 100;
  bool sat = false;
  const Sticks s = SticksFromCommand(c, scale, &sat);
  EXPECT_TRUE(sat);
  EXPECT_DOUBLE_EQ(s.right_y, 0.3);
  c.forward = NAN;
  EXPECT_TRUE(SticksFromCommand(c, scale).IsZero());
  EXPECT_TRUE(SticksFromCommand(Command{}, scale).IsZero());
  EXPECT_EQ(Sticks{}.Body(), "0.0000,0.0000,0.0000,0.0000");
}

TEST(ParseStickBody, AsTheAppParsesIt) {
  Sticks s;
  std::string err;
  ASSERT_TRUE(ParseStickBody("0.1,-0.2,3e-1,1,ignored", &s, &err));
  EXPECT_DOUBLE_EQ(s.right_x, 0.3);
  EXPECT_FALSE(ParseStickBody("0.1,0.2,0.3", &s, &err));
  EXPECT_NE(err.find("out of bounds"), std::string::npos);
  EXPECT_FALSE(ParseStickBody("a,0,0,0", &s, &err));
  EXPECT_EQ(err, "For input string: \"a\"");
}

}  // namespace
}  // namespace doac::wildbridge
