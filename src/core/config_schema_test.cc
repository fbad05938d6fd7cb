#include "core/config_schema.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "core/atomic_file.h"
#include "core/closest_name.h"
#include "core/error.h"

namespace doac {
namespace {

// The one-line error `f` throws (or "" when it does not throw).
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string Scratch() {
  const std::string dir = testing::TempDir() + "/config_schema_" +
                          testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                          std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(ClosestNameTest, PrefixThenEditDistance) {
  EXPECT_EQ(ClosestName("mavlink", {"make-models", "mavlink-selftest", "sim"}), "mavlink-selftest");
  EXPECT_EQ(ClosestName("sim-veh", {"sim", "sim-vehicle"}), "sim-vehicle");
  EXPECT_EQ(ClosestName("replya", {"replay", "trace"}), "replay");
  EXPECT_EQ(ClosestName("zzzzzz", {"replay", "trace"}), "");
  EXPECT_EQ(EditDistance("saftey", "safety"), 1);
}

TEST(ClosestNameTest, ABoundedDistanceIsTheFullOneCappedAtBoundPlusOne) {
  // The bounded table stops early: it must agree with the full one.
  std::mt19937 rng(7);
  const std::string alphabet = "ab.c_";
  for (int k = 0; k < 3000; ++k) {
    std::string a, b;
    for (int i = static_cast<int>(rng() % 12); i > 0; --i) a += alphabet[rng() % alphabet.size()];
    for (int i = static_cast<int>(rng() % 12); i > 0; --i) b += alphabet[rng() % alphabet.size()];
    const int full = EditDistance(a, b);
    for (int bound = 0; bound < 8; ++bound) {
      ASSERT_EQ(EditDistance(a, b, bound), std::min(full, bound + 1)) << a << " / " << b;
    }
  }
  EXPECT_EQ(EditDistance(std::string(4000, 'x'), "safety.max_speed_mps", 5), 6);
}

TEST(ConfigSchemaTest, UnknownSectionSuggestsTheWholeKey) {
  const std::string e = ErrorOf([] { LoadConfig("", {"saftey.max_speed_mps=100"}); });
  EXPECT_EQ(e,
            "--set saftey.max_speed_mps=100: unknown key saftey.max_speed_mps (did you mean "
            "safety.max_speed_mps?)");
}

TEST(ConfigSchemaTest, UnknownKeySuggestsTheClosest) {
  const std::string e = ErrorOf([] { LoadConfig("", {"safety.max_sped_mps=100"}); });
  EXPECT_NE(e.find("unknown key safety.max_sped_mps (did you mean safety.max_speed_mps?)"),
            std::string::npos)
      << e;
}

TEST(ConfigSchemaTest, UnknownKeyInFileNamesTheFile) {
  const std::string path = Scratch() + "/field.yaml";
  WriteFileAtomic(path, "mission:\n  orbit:\n    standof_m: 14\n");
  const std::string e = ErrorOf([&] { LoadConfig(path, {}); });
  EXPECT_EQ(e, path +
                   ": unknown key mission.orbit.standof_m (did you mean "
                   "mission.orbit.standoff_m?)");
}

TEST(ConfigSchemaTest, NonsenseValuesAreRefusedNamingKeyAndOrigin) {
  const struct {
    const char* set;
    const char* key;
  } kCases[] = {
      {"safety.min_alt_m=-1000", "safety.min_alt_m"},
      {"safety.max_speed_mps=1e300", "safety.max_speed_mps"},
      {"safety.min_standoff_m=1e9", "safety.min_standoff_m"},
      {"mission.orbit.standoff_m=0.0001", "mission.orbit.standoff_m"},
      {"sim.duration_s=-1", "sim.duration_s"},
      {"camera.width=99999999999", "camera.width"},
      {"sim.origin.lon_deg=1000", "sim.origin.lon_deg"},
      {"vehicle.sysid=0", "vehicle.sysid"},
      {"safety.battery_action=explode", "safety.battery_action"},
      {"camera.width=wide", "camera.width"},
      {"mission.orbit.default_direction=0", "mission.orbit.default_direction"},
      {"sim.herd=[{species: zebra, count: -3}]", "sim.herd[0].count"},
      {"species.zebra.surfaces=[left, upside]", "species.zebra.surfaces"},
  };
  for (const auto& c : kCases) {
    const std::string e = ErrorOf([&] { LoadConfig("", {c.set}); });
    EXPECT_EQ(e.rfind(std::string("--set ") + c.set + ": " + c.key + ":", 0), 0u)
        << c.set << " -> " << e;
  }
}

TEST(ConfigSchemaTest, SensibleValuesPass) {
  EXPECT_EQ(ErrorOf([] {
              LoadConfig("", {"safety.max_speed_mps=4", "mission.orbit.standoff_m=13",
                              "species.okapi.body_length_m=2.1", "sim.herd=[{species: okapi}]",
                              "sim.species.zebra.flee_speed_mps=9", "mission.classes=[0, zebra]",
                              "mission.class_names=[zebra, giraffe]", "sim.seed=7",
                              "vehicle.gimbal_pitch_deg=-45", "sim.drone=null"});
            }),
            "");
}

TEST(ConfigSchemaTest, RelationsBetweenKeys) {
  EXPECT_EQ(ErrorOf([] { LoadConfig("", {"mission.orbit.standoff_m=8"}); }),
            "--set: safety.min_standoff_m (10) must not exceed mission.orbit.standoff_m (8)");
  EXPECT_EQ(ErrorOf([] { LoadConfig("", {"safety.min_alt_m=70"}); }),
            "--set: safety.min_alt_m (70) must be below safety.max_alt_m (60)");
  EXPECT_EQ(ErrorOf([] {
              LoadConfig("", {"mission.orbit.standoff_m=8", "safety.min_standoff_m=5"});
            }),
            "");
}

TEST(ConfigSchemaTest, MovedKeysSayWhereTheyWent) {
  EXPECT_EQ(ErrorOf([] { LoadConfig("", {"vehicle.heartbeat_timeout_s=2"}); }),
            "--set vehicle.heartbeat_timeout_s=2: vehicle.heartbeat_timeout_s is now "
            "safety.heartbeat_timeout_s");
  EXPECT_NE(ErrorOf([] { LoadConfig("", {"mission.profile=paper"}); }).find("--profile"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              LoadConfig("", {"sim.drone.gimbal_pitch_deg=-40"});
            }).find("vehicle.gimbal_pitch_deg"),
            std::string::npos);
}

TEST(ConfigSchemaTest, RecursiveAliasIsRefusedNotACrash) {
  const std::string dir = Scratch();
  WriteFileAtomic(dir + "/loop.yaml", "sim: &a\n  drone: *a\n");
  EXPECT_NE(ErrorOf([&] { LoadConfig(dir + "/loop.yaml", {}); }).find("recursive YAML alias"),
            std::string::npos);
  WriteFileAtomic(dir + "/list.yaml", "a: &x [*x]\n");
  EXPECT_NE(ErrorOf([&] { LoadConfigFile(dir + "/list.yaml"); }).find(dir + "/list.yaml: "),
            std::string::npos);
  // Aliases of aliases: 10^7 values from a few lines.
  std::string bomb = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (char c = 'b'; c <= 'h'; ++c) {
    const char p = static_cast<char>(c - 1);
    bomb += std::string(1, c) + ": &" + c + " [";
    for (int i = 0; i < 10; ++i) bomb += std::string(i ? ", *" : "*") + p;
    bomb += "]\n";
  }
  WriteFileAtomic(dir + "/bomb.yaml", bomb);
  EXPECT_NE(ErrorOf([&] { LoadConfigFile(dir + "/bomb.yaml"); }).find("values"), std::string::npos);
}

TEST(ConfigSchemaTest, ConfigPathMustBeARegularFile) {
  const std::string dir = Scratch();
  EXPECT_EQ(ErrorOf([&] { LoadConfig(dir, {}); }),
            dir + ": is a directory, expected a YAML or JSON file");
  EXPECT_EQ(ErrorOf([&] { LoadConfig(dir + "/nope.yaml", {}); }), dir + "/nope.yaml: no such file");
  EXPECT_NE(ErrorOf([&] { LoadConfig("/dev/null", {}); }).find("not a regular file"),
            std::string::npos);
}

TEST(ConfigSchemaTest, DefaultsPassTheirOwnChecksAndReadBack) {
  const Json d = DefaultConfig();
  EXPECT_EQ(ErrorOf([&] { CheckConfigLayer(d, "defaults"); }), "");
  EXPECT_EQ(ErrorOf([&] { CheckConfigRelations(d); }), "");
  // The file leaves out (comments) keys whose default differs in doac sim.
  Json real_only = d;
  for (const ConfigKey& k : ConfigKeys()) {
    if (k.sim_value.is_null()) continue;
    const size_t dot = k.path.rfind('.');
    real_only[k.path.substr(0, dot)].erase(k.path.substr(dot + 1));
  }
  const Json y = ParseConfigText(DefaultConfigYaml(), "dump");
  EXPECT_EQ(y, real_only);
}

TEST(ConfigSchemaTest, EveryKeyHasDocAndAValidDefault) {
  for (const ConfigKey& k : ConfigKeys()) {
    EXPECT_FALSE(k.doc.empty()) << k.path;
    if (k.value.is_null()) continue;
    Json layer = Json::object();
    if (k.path.find('*') != std::string::npos || k.path.find("[]") != std::string::npos) continue;
    ApplyOverride(&layer, k.path + "=" + k.value.dump());
    EXPECT_EQ(ErrorOf([&] { CheckConfigLayer(layer, "t"); }), "") << k.path;
  }
}

TEST(ConfigSchemaTest, DefaultYamlIsTheDump) {
  const std::string file = ReadFile(std::string(DOAC_SOURCE_DIR) + "/config/default.yaml");
  EXPECT_EQ(file, DefaultConfigYaml())
      << "config/default.yaml is stale: build/doac config --dump-defaults > config/default.yaml";
}

TEST(ConfigSchemaTest, DocsHoldTheGeneratedTables) {
  const std::string doc = ReadFile(std::string(DOAC_SOURCE_DIR) + "/docs/config.md");
  const std::string begin = "<!-- BEGIN doac config --markdown -->\n";
  const std::string end = "<!-- END doac config --markdown -->";
  const size_t b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), ConfigMarkdown())
      << "docs/config.md is stale: paste the output of build/doac config --markdown";
}

TEST(ConfigSchemaTest, FindsKeysThroughWildcards) {
  ASSERT_NE(FindConfigKey("species.okapi.body_length_m"), nullptr);
  EXPECT_EQ(FindConfigKey("species.okapi.body_length_m")->path, "species.*.body_length_m");
  EXPECT_TRUE(IsConfigPath("mission.orbit"));
  EXPECT_TRUE(IsConfigPath("sim.herd"));
  EXPECT_FALSE(IsConfigPath("mission.profile"));
}

}  // namespace
}  // namespace doac
