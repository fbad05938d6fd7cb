// The command line as a user meets it: wrong commands, out-of-range flags
// and bad configuration are refused with one line naming them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/atomic_file.h"
#include "tests/cli/run_doac.h"

namespace doac::testing {
namespace {

std::string Scratch() {
  const std::string dir = ::testing::TempDir() + "/cli_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                          std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Each run is refused: non-zero exit (not a crash, not a timeout), and its
// message says the second string. The commands run at once.
void ExpectAllRefused(const std::vector<std::pair<std::string, std::string>>& cases) {
  std::vector<std::string> args;
  for (const auto& c : cases) args.push_back(c.first);
  const std::vector<RunResult> runs = RunDoacAll(args, 30);
  for (size_t i = 0; i < cases.size(); ++i) {
    const RunResult& r = runs[i];
    EXPECT_NE(r.status, 0) << cases[i].first << "\n" << r.output;
    EXPECT_LT(r.status, 124) << cases[i].first << " crashed or ran on\n" << r.output;
    EXPECT_NE(r.output.find(cases[i].second), std::string::npos) << cases[i].first << "\n"
                                                                 << r.output;
  }
}

TEST(CliTest, UnknownCommandNamesTheClosestWithOrWithoutHelp) {
  const std::string want = "unknown command 'mavlink' (did you mean mavlink-selftest?)";
  ExpectAllRefused({{"mavlink", want}, {"mavlink --help", want}});
  EXPECT_EQ(RunDoac("mavlink-selftest --help").status, 0);
}

TEST(CliTest, MistypedFlagNamesTheClosestFlagOfItsCommand) {
  ExpectAllRefused({{"trace x.mp4 --detector d.pt --pipline split -o t.jsonl",
                     "--pipline: no such flag of doac trace (did you mean --pipeline?)"},
                    {"replay x.mp4 --out r --no-imgs",
                     "--no-imgs: no such flag of doac replay (did you mean "
                     "--no-images?)"}});
}

TEST(CliTest, OutOfRangeFlagsAreRefusedNamingTheFlag) {
  const std::string bench = "bench --detector /nonexistent.torchscript ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {bench + "--conf 2", "--conf"},
      {bench + "--iou -1", "--iou"},
      {bench + "--max-det -5", "--max-det"},
      {bench + "--tile-overlap 1.5", "--tile-overlap"},
      {bench + "--imgsz -64", "--imgsz"},
      {bench + "--threads -1", "--threads"},
      {bench + "--conf nan", "--conf"},
      {"fly --vehicle sim --video /nonexistent.mp4 --detector /nonexistent --max-seconds -1",
       "--max-seconds"},
      // Would run until ^C if accepted; the timeout catches that.
      {"sim-vehicle --mavlink udp://127.0.0.1:0 --duration -1", "--duration"},
      {"sim --seed -1 --no-outputs", "--seed"},
      {"sim --set vehicle.sysid=0 --no-outputs", "vehicle.sysid"},
  };
  ExpectAllRefused(cases);
}

TEST(CliTest, BadConfigurationIsRefusedBeforeAnythingRuns) {
  const std::string dir = Scratch();
  WriteFileAtomic(dir + "/loop.yaml", "sim: &a\n  drone: *a\n");
  WriteFileAtomic(dir + "/scenario.yaml", "sim:\n  herd: [{species: zebra, cuont: 3}]\n");
  ExpectAllRefused({
      {"sim --no-outputs --set saftey.max_speed_mps=100",
       "--set saftey.max_speed_mps=100: unknown key saftey.max_speed_mps (did you mean "
       "safety.max_speed_mps?)"},
      {"sim --no-outputs --set safety.max_sped_mps=100", "did you mean safety.max_speed_mps?"},
      {"fly --vehicle sim --video /x.mp4 --detector /x --set safety.min_alt_m=-1000",
       "safety.min_alt_m"},
      {"replay /x.jsonl --out " + dir + "/out --config " + dir, dir + ": is a directory"},
      {"sim-vehicle --mavlink udp://127.0.0.1:0 --duration 1 --config " + dir + "/loop.yaml",
       "recursive YAML alias"},
      {"sim --no-outputs --scenario " + dir + "/scenario.yaml",
       dir + "/scenario.yaml: unknown key sim.herd[0].cuont"},
  });
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
}

TEST(CliTest, EveryCommandThatReadsConfigurationTakesConfigAndSet) {
  const std::vector<std::string> commands = {"fly",   "replay", "sim",   "sim-vehicle",
                                             "batch", "export", "config"};
  std::vector<std::string> args;
  for (const std::string& c : commands) args.push_back(c + " --help");
  const std::vector<RunResult> runs = RunDoacAll(args);
  for (size_t i = 0; i < commands.size(); ++i) {
    EXPECT_EQ(runs[i].status, 0) << commands[i];
    EXPECT_NE(runs[i].output.find("--config"), std::string::npos) << commands[i];
    EXPECT_NE(runs[i].output.find("--set"), std::string::npos) << commands[i];
  }
}

TEST(CliTest, DumpDefaultsIsConfigDefaultYaml) {
  const RunResult r = RunDoac("config --dump-defaults");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, ReadFile(std::string(DOAC_SOURCE_DIR) + "/config/default.yaml"))
      << "regenerate: build/doac config --dump-defaults > config/default.yaml";
}

TEST(CliTest, ConfigPrintsWhatApplies) {
  const RunResult r = RunDoac("config --set safety.max_speed_mps=4");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("\"max_speed_mps\": 4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"max_alt_m\": 60"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace doac::testing
