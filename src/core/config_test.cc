#include "core/config.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace doac {
namespace {

TEST(ConfigTest, YamlScalarsGetTypes) {
  Json j = ParseConfigText("a: {n: 3, x: 0.5, b: true, s: hello, q: '12'}\n", "t");
  EXPECT_TRUE(j["a"]["n"].is_number_integer());
  EXPECT_DOUBLE_EQ(j["a"]["x"].get<double>(), 0.5);
  EXPECT_TRUE(j["a"]["b"].get<bool>());
  EXPECT_EQ(j["a"]["s"], "hello");
  EXPECT_TRUE(j["a"]["q"].is_string());
}

TEST(ConfigTest, OverrideCreatesNestedKeys) {
  Json j = Json::object();
  ApplyOverride(&j, "mission.orbit.standoff_m=12.5");
  ApplyOverride(&j, "mission.profile=paper");
  EXPECT_DOUBLE_EQ(j["mission"]["orbit"]["standoff_m"].get<double>(), 12.5);
  EXPECT_EQ(j["mission"]["profile"], "paper");
  EXPECT_THROW(ApplyOverride(&j, "novalue"), Error);
}

TEST(ConfigTest, WrongTypeNamesTheKey) {
  Json j = ParseConfigText("safety: {max_speed_mps: fast}", "t");
  try {
    GetNumber(j["safety"], "max_speed_mps", 1.0, "safety");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("safety.max_speed_mps"), std::string::npos);
  }
}

TEST(ConfigTest, BadYamlNamesOriginAndLine) {
  try {
    ParseConfigText("a: 1\nb: [1, 2\n", "my.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("my.yaml"), std::string::npos);
  }
}

TEST(ConfigTest, TextThatIsNotUtf8IsRefusedWithItsLine) {
  // Found by fuzz/config_fuzz: a bad byte in a value later threw from the
  // schema's error message instead of a clear refusal.
  try {
    ParseConfigText("mission:\n  profile: orb\xD8\n", "bad.yaml");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "bad.yaml: line 2: not UTF-8 text (byte 0xD8)");
  }
  Json cfg = Json::object();
  EXPECT_THROW(ApplyOverride(&cfg, "mission.profile=\xFF"), Error);
}

TEST(ConfigTest, DigestIsStableAndSensitive) {
  Json a = ParseConfigText("x: 1\ny: 2", "t");
  Json b = ParseConfigText("y: 2\nx: 1", "t");
  Json c = ParseConfigText("x: 1\ny: 3", "t");
  EXPECT_EQ(ConfigDigest(a), ConfigDigest(b));
  EXPECT_NE(ConfigDigest(a), ConfigDigest(c));
  EXPECT_EQ(ConfigDigest(a).size(), 16u);
}

TEST(ConfigTest, CameraFocalLength) {
  CameraConfig c;
  c.width = 1000;
  c.hfov_deg = 90;
  EXPECT_NEAR(c.FocalPx(), 500.0, 1e-9);
}

}  // namespace
}  // namespace doac
