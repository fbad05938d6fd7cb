#include "core/config.h"

#include <gtest/gtest.h>

#include <string>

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

TEST(ConfigTest, ControlBytesAreRefusedWithTheirLine) {
  // Found by fuzz/config_fuzz: a NUL and a control byte inside a key came
  // out of yaml-cpp as a byte that is not UTF-8, and the schema's message
  // about the unknown key threw instead of refusing.
  const std::string text("mission:\n  pr\x03\x00_ttas, 2, [1, 2, &a x, *a]\n", 42);
  try {
    ParseConfigText(text, "bad.yaml");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("bad.yaml: line 2: ", 0), 0u) << e.what();
  }
  EXPECT_NO_THROW(ParseConfigText("mission:  # a\tcomment\r\n  species: zebra\r\n", "crlf.yaml"));
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseConfigText(text, "f.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string Repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

TEST(ConfigTest, DeepNestingIsRefusedBeforeTheParserRecurses) {
  const std::string want = "f.yaml: nesting deeper than 64 levels at line ";
  EXPECT_EQ(ErrorOf(Repeat("[", 100000)), want + "1");
  EXPECT_EQ(ErrorOf("a: 1\nb: " + Repeat("{c: ", 100000)), want + "2");
  EXPECT_EQ(ErrorOf("a:\n  " + Repeat("- ", 100000) + "x\n"), want + "2");
  EXPECT_EQ(ErrorOf("a:\n" + Repeat("  [\n", 70)), want + "64");
  std::string block;
  for (int i = 0; i < 70; ++i) block += std::string(i, ' ') + "k:\n";
  EXPECT_EQ(ErrorOf(block), want + "65");
  // --set values too.
  Json j = Json::object();
  try {
    ApplyOverride(&j, "sim.x=" + Repeat("[", 100000));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).substr(0, 30), "--set sim.x=[[[[[[[[[[[[[[[[[[");
    EXPECT_NE(std::string(e.what()).find(": nesting deeper than 64 levels at line 1"),
              std::string::npos);
  }
  // Brackets in strings, comments, plain scalars and block scalars are no nesting.
  const std::string many = Repeat("[", 100);
  const Json ok = ParseConfigText("a: '" + many + "'\nb: \"" + many + "\"  # " + many + "\nc: x" +
                                      many + "\nd: |\n  " + many + "\n  " + many +
                                      "\ne: [1, [2, {f: 'it''s ]]'}], \"]\"]\n",
                                  "f.yaml");
  EXPECT_EQ(ok["a"], many);
  EXPECT_EQ(ok["c"], "x" + many);
  EXPECT_EQ(ok["d"], many + "\n" + many + "\n");
  EXPECT_EQ(ok["e"][1][1]["f"], "it's ]]");
  // Ordinary depth is fine, flow and block.
  EXPECT_NO_THROW(ParseConfigText("a: " + Repeat("[", 60) + Repeat("]", 60), "f.yaml"));
  EXPECT_NO_THROW(ParseConfigText("a:\n  - - - [1, {b: [2]}]\n  - c: 1\n    d: 2\n", "f.yaml"));
}

TEST(ConfigTest, DuplicateKeysAndSectionsAreRefused) {
  EXPECT_EQ(ErrorOf("safety:\n  max_speed_mps: 3\n  max_alt_m: 40\n  max_speed_mps: 9\n"),
            "f.yaml line 4: key `safety.max_speed_mps` given twice (first at line 2)");
  EXPECT_EQ(ErrorOf("sim:\n  seed: 1\nsafety: {}\nsim:\n  seed: 2\n"),
            "f.yaml line 4: key `sim` given twice (first at line 1)");
  EXPECT_EQ(ErrorOf("sim: {herd: [{species: zebra, count: 2, count: 3}]}\n"),
            "f.yaml line 1: key `sim.herd[0].count` given twice (first at line 1)");
  EXPECT_EQ(ErrorOf("{\"a\": {\"b\": 1,\n \"b\": 2}}"),
            "f.yaml line 2: key `a.b` given twice (first at line 1)");
  // The same name in different sections is no duplicate.
  EXPECT_NO_THROW(ParseConfigText("a: {x: 1}\nb: {x: 2}\n", "f.yaml"));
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
