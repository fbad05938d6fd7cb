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
RunResult Shell(const std::string& script) {
  RunResult r;
  FILE* p = ::popen(("timeout 60 sh -c '" + script + "'").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int st = ::pclose(p);
  if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) r.status = 128 + WTERMSIG(st);
  return r;
}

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

}  // namespace
}  // namespace doac::testing
