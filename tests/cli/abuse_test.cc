// The command line under abuse (issue 26): outputs that would destroy the
// inputs, full disks and closed pipes, hostile configs and manifests, and
// flag values at the edges. Each is refused with one line naming the file,
// flag or key, or, where the command can go on, warned about.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/atomic_file.h"
#include "tests/cli/run_doac.h"

namespace doac::testing {
namespace {

namespace fs = std::filesystem;

std::string Scratch() {
  const std::string dir = ::testing::TempDir() + "/abuse_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                          std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs a /bin/sh command line (redirections of its own) and returns its exit
// status and what it printed on the stdout of the shell.
RunResult Shell(const std::string& script) { return RunShell(script); }

// Refused: exit status 2 (bad input, not a crash or a timeout), one line that
// holds `want`.
void ExpectRefused(const RunResult& r, const std::string& want, const std::string& what) {
  EXPECT_EQ(r.status, 2) << what << "\n" << r.output;
  EXPECT_NE(r.output.find(want), std::string::npos) << what << "\n" << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << what << ": not one line\n" << r.output;
}

const char kEventsHeader[] = "frame_idx,state,forward,lateral,vertical,yaw\n";

// A small mission folder: four frames, one capture record, a report.
std::string MakeRun(const std::string& root) {
  const std::string run = root + "/run";
  WriteFileAtomic(run + "/events.csv", std::string(kEventsHeader) +
                                           "1,SEARCH,0,0,0,0\n2,APPROACH,1,0,0,0\n"
                                           "3,CAPTURE,0,0,0,0\n4,DONE,0,0,0,0\n");
  WriteFileAtomic(run + "/captures/000003.json",
                  R"({"frame": 3, "time_s": 0.0667, "reason": "ratio_threshold"})");
  WriteFileAtomic(run + "/report.md", "# report\n");
  return run;
}

TEST(AbuseTest, ReviewRefusesToWriteOverTheRunsOwnFiles) {
  const std::string dir = Scratch();
  const std::string run = MakeRun(dir);
  fs::create_symlink(run + "/events.csv", dir + "/link.html");
  const std::vector<std::string> victims = {run + "/events.csv", run + "/captures/000003.json",
                                            run + "/report.md", dir + "/link.html"};
  std::vector<std::string> before;
  for (const std::string& v : victims) before.push_back(ReadFile(v));
  std::vector<std::string> args;
  for (const std::string& v : victims) args.push_back("review " + run + " --out " + v);
  const std::vector<RunResult> runs = RunDoacAll(args);
  for (size_t i = 0; i < victims.size(); ++i) {
    ExpectRefused(runs[i], "--out " + victims[i] + ": is ", args[i]);
    EXPECT_EQ(ReadFile(victims[i]), before[i]) << victims[i];
  }
  // A page written before is a page, not an input: it is replaced.
  for (int i = 0; i < 2; ++i) {
    const RunResult r = RunDoac("review " + run + " --out " + run + "/review.html");
    EXPECT_EQ(r.status, 0) << r.output;
  }
  EXPECT_NE(ReadFile(run + "/review.html").find("doac mission review"), std::string::npos);
}

// What a command prints as its result is checked like a file it writes: a
// full disk (/dev/full) or a closed stdout is one line and a non-zero exit.
TEST(AbuseTest, StdoutWriteErrorsAreReported) {
  const std::string doac = DoacBinary();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"config --dump-defaults 2>&1 >/dev/full", "write failed"},
      {"config --markdown 2>&1 >/dev/full", "write failed"},
      {"config --set safety.max_speed_mps=4 2>&1 >/dev/full", "write failed"},
      {"--help 2>&1 >/dev/full", "write failed"},
      {"config --dump-defaults 2>&1 >&-", "closed; the output is lost"},
      {"config --markdown 2>&1 >&-", "closed; the output is lost"},
  };
  for (const auto& [args, why] : cases) {
    const RunResult r = Shell(doac + " " + args);
    EXPECT_EQ(r.status, 1) << args << "\n" << r.output;
    EXPECT_EQ(r.output.rfind("doac: error: stdout: " + why, 0), 0u) << args << "\n" << r.output;
    EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << args << ": not one line\n" << r.output;
  }
  // A closed stdout does not become the first file the command writes.
  const std::string dir = Scratch();
  const std::string run = MakeRun(dir);
  const RunResult r = Shell(doac + " review " + run + " --out " + dir + "/page.html 2>&1 >&-");
  EXPECT_EQ(r.status, 1) << r.output;
  const std::string page = ReadFile(dir + "/page.html");
  EXPECT_EQ(page.find("review: "), std::string::npos) << "stdout went into the page";
  EXPECT_NE(page.find("</html>"), std::string::npos);
}

TEST(AbuseTest, BatchRefusesABinaryManifestNamingItsLine) {
  const std::string dir = Scratch();
  WriteFileAtomic(dir + "/prog", std::string("\x7f"
                                             "ELF\x02\x01\x01\0\0\0\0\x03\0>\0\x01",
                                             16));
  WriteFileAtomic(dir + "/clip.mp4", "x");
  WriteFileAtomic(dir + "/list.txt", "# clips\nclip.mp4\nclip\xff\xfe.mp4\n");
  const std::vector<RunResult> runs =
      RunDoacAll({"batch " + dir + "/prog --out " + dir + "/out --detector /nonexistent",
                  "batch " + dir + "/list.txt --out " + dir + "/out --detector /nonexistent"});
  ExpectRefused(runs[0], dir + "/prog:1: not a text manifest (control character 0x7f at column 1)",
                "prog");
  EXPECT_EQ(runs[0].output.find("ELF"), std::string::npos) << runs[0].output;
  ExpectRefused(runs[1], dir + "/list.txt:3: not a text manifest (invalid UTF-8 at column 5)",
                "list.txt");
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(AbuseTest, TrainPoseFlagsOutsideTheirRangesAreRefused) {
  const std::string dir = Scratch();
  const std::string base =
      "train-pose --data " + dir + "/crops --backbone " + dir + "/b.pth --out " + dir + "/pose.pt ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--lr 1e30", "--lr 1e+30: must be in (0, 1]"},
      {"--lr inf", "--lr inf: must be in (0, 1]"},
      {"--lr 0", "--lr 0: must be in (0, 1]"},
      {"--weight-decay 5", "--weight-decay 5: must be in [0, 1]"},
      {"--views 100000", "--views 100000: must be in [1, 100]"},
      {"--epochs 2000000000", "--epochs 2e+09: must be in [1, 100000]"},
      {"--label-smoothing 1", "--label-smoothing 1: must be in [0, 1)"},
  };
  std::vector<std::string> args;
  for (const auto& c : cases) args.push_back(base + c.first);
  const std::vector<RunResult> runs = RunDoacAll(args);
  for (size_t i = 0; i < cases.size(); ++i) ExpectRefused(runs[i], cases[i].second, args[i]);
  EXPECT_FALSE(fs::exists(dir + "/pose.pt"));
}

TEST(AbuseTest, ZeroIsRefusedWhereNegativesAre) {
  const std::string dir = Scratch();
  const std::string run = MakeRun(dir);
  WriteFileAtomic(dir + "/clips/a.mp4", "x");
  const std::vector<std::string> args = {
      "fly --vehicle sim --video /nonexistent.mp4 --detector /nonexistent --out " + dir +
          "/fly --takeoff 0",
      "export " + run + " --to coco --out " + dir + "/coco --best 0",
      "batch " + dir + "/clips --out " + dir + "/batch --detector /nonexistent --emit-sbatch " +
          dir + "/job.sbatch --array 0",
  };
  const std::vector<RunResult> runs = RunDoacAll(args);
  ExpectRefused(runs[0], "--takeoff 0: take-off altitude must be a number in (0, 60] m", args[0]);
  EXPECT_FALSE(fs::exists(dir + "/fly"));
  ExpectRefused(runs[1], "--best: 0 is outside [1, 1000]", args[1]);
  EXPECT_FALSE(fs::exists(dir + "/coco"));
  ExpectRefused(runs[2], "--array: 0 is outside [1, 1e+06]", args[2]);
  EXPECT_FALSE(fs::exists(dir + "/job.sbatch"));
}

TEST(AbuseTest, ExportOfNoCapturesIsRefusedAndWritesNothing) {
  const std::string dir = Scratch();
  fs::create_directories(dir + "/empty");
  fs::create_directories(dir + "/quiet/captures");  // a run that kept no captures
  WriteFileAtomic(dir + "/quiet/events.csv", std::string(kEventsHeader) + "1,SEARCH,0,0,0,0\n");
  const std::vector<std::string> args = {
      "export " + dir + "/empty --to coco --out " + dir + "/o1",
      "export " + dir + "/quiet --to wildbook --out " + dir + "/o2",
      "export " + dir + "/quiet " + dir + "/quiet/ --to lca --out " + dir + "/o3",
  };
  const std::vector<RunResult> runs = RunDoacAll(args);
  ExpectRefused(runs[0], dir + "/empty: not a doac run folder", args[0]);
  ExpectRefused(runs[1], dir + "/quiet: holds no capture record (captures/*.json)", args[1]);
  ExpectRefused(runs[2], "none of the 2 runs holds a capture record", args[2]);
  for (const char* o : {"/o1", "/o2", "/o3"}) EXPECT_FALSE(fs::exists(dir + o)) << o;
}

// A crashed flight's run is what one most wants to review: the page is
// written without the torn rows, with one warning line naming the file and
// line, and says it is partial.
TEST(AbuseTest, ReviewOfATornEventsCsvWarnsAndMarksThePage) {
  const std::string dir = Scratch();
  const std::string run = MakeRun(dir);
  WriteFileAtomic(run + "/events.csv", std::string(kEventsHeader) +
                                           "1,SEARCH,0,0,0,0\n2,APPROACH,1,0\n"
                                           "3,CAPTURE,0,0,0,0\n4,DONE,0,0,0,0\n5,DO");
  const RunResult r = RunDoac("review " + run + " --out " + dir + "/page.html");
  EXPECT_EQ(r.status, 0) << r.output;
  const std::string warning = "review: warning: " + run +
                              "/events.csv:3: torn row (4 fields, the header has 6) and 1 more; "
                              "left out, the page is partial\n";
  EXPECT_NE(r.output.find(warning), std::string::npos) << r.output;
  const std::string page = ReadFile(dir + "/page.html");
  EXPECT_NE(page.find("/events.csv:3: torn row"), std::string::npos);
  EXPECT_NE(page.find("Partial run:"), std::string::npos);
  // Only the last row cut: named as such.
  WriteFileAtomic(run + "/events.csv", std::string(kEventsHeader) + "1,SEARCH,0,0,0,0\n2,SEA");
  const RunResult cut = RunDoac("review " + run + " --out " + dir + "/page.html");
  EXPECT_EQ(cut.status, 0) << cut.output;
  EXPECT_NE(cut.output.find(run + "/events.csv:3: torn row (cut off before its line end); left "
                                  "out, the page is partial"),
            std::string::npos)
      << cut.output;
}

// 2^64-1 is out of range, not "frame -1".
TEST(AbuseTest, HugeFrameNumbersAreOutOfRange) {
  const std::string dir = Scratch();
  const std::string run = MakeRun(dir);
  const std::string rec = run + "/captures/000003.json";
  WriteFileAtomic(rec, R"({"source": "v.mp4", "profile": "orbit", "frame": 18446744073709551615,)"
                       R"( "time_s": 1, "reason": "ratio_threshold"})");
  const std::vector<std::string> args = {"review " + run + " --out " + dir + "/page.html",
                                         "export " + run + " --to coco --out " + dir + "/coco"};
  const std::vector<RunResult> runs = RunDoacAll(args);
  const std::string want =
      rec + ": \"frame\" 18446744073709551615 is out of range (at most 9223372036854775807)";
  for (size_t i = 0; i < args.size(); ++i) ExpectRefused(runs[i], want, args[i]);
  EXPECT_FALSE(fs::exists(dir + "/page.html"));
  EXPECT_FALSE(fs::exists(dir + "/coco"));
}

}  // namespace
}  // namespace doac::testing
