#include "tests/cli/docs_check.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "core/atomic_file.h"
#include "tests/cli/run_doac.h"

namespace doac::testing {
namespace {

// Every command's --help from one `doac --help-all`; "" for no such command.
std::function<std::string(const std::string&)> Helps() {
  const RunResult r = RunDoac("--help-all");
  EXPECT_EQ(r.status, 0) << r.output;
  auto helps = std::make_shared<std::map<std::string, std::string>>(SplitHelpAll(r.output));
  EXPECT_GT(helps->size(), 10u) << r.output;
  return [helps](const std::string& c) { return helps->count(c) ? helps->at(c) : ""; };
}

std::string Scratch() {
  const std::string dir = ::testing::TempDir() + "/docs_check_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                          std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

TEST(DocsCheckTest, ReadmeAndDocsNameOnlyRealCommandsFlagsAndKeys) {
  const std::string src = DOAC_SOURCE_DIR;
  std::vector<std::string> files = {src + "/README.md"};
  for (const auto& e : std::filesystem::directory_iterator(src + "/docs")) {
    if (e.path().extension() == ".md") files.push_back(e.path().string());
  }
  ASSERT_GT(files.size(), 3u);
  const std::vector<std::string> problems = CheckDocs(files, Helps());
  EXPECT_TRUE(problems.empty()) << Joined(problems);
}

TEST(DocsCheckTest, HelpAllSplitsIntoCommands) {
  const auto help = Helps();
  EXPECT_NE(help("sim").find("--scenario"), std::string::npos);
  EXPECT_EQ(help("sim").find("--mavlink"), std::string::npos);  // sim-vehicle's flag
  EXPECT_NE(help("sim-vehicle").find("--mavlink"), std::string::npos);
  EXPECT_EQ(help("mavlink"), "");
}

TEST(DocsCheckTest, FindsCommandsInCodeBlocksSpansAndContinuations) {
  const DocScan s = ScanMarkdown("t.md",
                                 "Prose: doac flies (not a command).\n"
                                 "```sh\n"
                                 "build/doac sim --scenario herd \\\n"
                                 "  --no-outputs   # --not-a-flag in a comment\n"
                                 "```\n"
                                 "Use `doac replay --profile orbit` and `safety.max_speed_mps`.\n"
                                 "    doac trace SOURCE --detector D [--pose P]\n");
  ASSERT_EQ(s.commands.size(), 3u);
  EXPECT_EQ(s.commands[0].command, "sim");
  EXPECT_EQ(s.commands[0].line, 3);
  EXPECT_EQ(s.commands[0].flags, (std::vector<std::string>{"--scenario", "--no-outputs"}));
  EXPECT_EQ(s.commands[1].command, "replay");
  EXPECT_EQ(s.commands[1].line, 6);
  EXPECT_EQ(s.commands[2].flags, (std::vector<std::string>{"--detector", "--pose"}));
  ASSERT_EQ(s.keys.size(), 1u);
  EXPECT_EQ(s.keys[0].key, "safety.max_speed_mps");
}

TEST(DocsCheckTest, PlantedMistakesFailWithFileAndLine) {
  const std::string path = Scratch() + "/planted.md";
  WriteFileAtomic(
      path,
      "# Planted\n"
      "\n"
      "```sh\n"
      "doac sim --scenario herd --no-such-flag\n"
      "doac mavlink --help\n"
      "doac sim --set safety.max_sped_mps=4\n"
      "```\n"
      "The key `mission.orbit.standof_m` and `--set mission.profile=paper`.\n"
      "```yaml\n"
      "safety: {max_speed_mps: 1e300}\n"
      "```\n"
      "Fine: `doac sim --json` and `sim.herd[0].count` and `species.<name>.surfaces`.\n");
  const std::vector<std::string> p = CheckDocs({path}, Helps());
  const std::string all = Joined(p);
  EXPECT_EQ(p.size(), 6u) << all;
  EXPECT_NE(all.find(path + ":4: doac sim: no flag --no-such-flag"), std::string::npos) << all;
  EXPECT_NE(all.find(path + ":5: doac mavlink: no such command"), std::string::npos) << all;
  EXPECT_NE(all.find(path + ":6: --set safety.max_sped_mps: no such configuration key"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find(path + ":8: mission.orbit.standof_m: no such configuration key"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find(path + ":8: mission.profile: no such configuration key"), std::string::npos)
      << all;
  EXPECT_NE(all.find(path + ":10: YAML block: safety.max_speed_mps"), std::string::npos) << all;
}

}  // namespace
}  // namespace doac::testing
