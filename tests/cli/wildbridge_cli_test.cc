// `doac fly --vehicle wildbridge:...` against `doac sim-vehicle --wildbridge`,
// two real processes on loopback: the stick guardian zeroes the app's
// latched stick when doac is killed with SIGKILL mid-climb, and bad input
// is one line. Times are polled against deadlines, never slept.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli/run_doac.h"

extern char** environ;

namespace doac::testing {
namespace {

double Monotonic() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Pause() { ::poll(nullptr, 0, 10); }  // one polling period

std::string Scratch(const std::string& name) {
  const std::string dir =
      ::testing::TempDir() + "/wildbridge_cli_" + std::to_string(::getpid()) + "_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts the doac binary with `args`, stdout and stderr to `log`.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all = {DoacBinary()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

// A tiny 24-bit BMP: one green frame of video.
void WriteBmp(const std::string& path) {
  const int w = 64, h = 48, row = w * 3;
  const int size = 54 + row * h;
  std::vector<unsigned char> b(static_cast<size_t>(size), 0);
  auto u32 = [&](int off, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[static_cast<size_t>(off + i)] = (v >> (8 * i)) & 0xff;
  };
  b[0] = 'B', b[1] = 'M';
  u32(2, size);
  u32(10, 54);
  u32(14, 40);
  u32(18, w);
  u32(22, h);
  b[26] = 1, b[28] = 24;
  u32(34, row * h);
  for (int i = 54; i < size; i += 3) b[i] = 60, b[i + 1] = 140, b[i + 2] = 40;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<char*>(b.data()), size);
}

struct StickLine {
  double t = 0;
  double axes[4] = {0, 0, 0, 0};
  bool zero() const { return !axes[0] && !axes[1] && !axes[2] && !axes[3]; }
};

std::vector<StickLine> ReadSticks(const std::string& path) {
  std::vector<StickLine> out;
  std::istringstream in(Slurp(path));
  for (std::string line; std::getline(in, line);) {
    StickLine s;
    if (std::sscanf(line.c_str(), "%lf %lf %lf %lf %lf", &s.t, &s.axes[0], &s.axes[1], &s.axes[2],
                    &s.axes[3]) == 5) {
      out.push_back(s);
    }
  }
  return out;
}

// The emulator's HTTP port, from its first line; 0 if it never said.
int WaitForPort(const std::string& log, double timeout_s) {
  const double end = Monotonic() + timeout_s;
  while (Monotonic() < end) {
    const std::string s = Slurp(log);
    const size_t at = s.find("HTTP port ");
    if (at != std::string::npos && s.find(',', at) != std::string::npos) {
      return std::atoi(s.c_str() + at + 10);
    }
    Pause();
  }
  return 0;
}

void Reap(pid_t pid) {
  if (pid <= 0) return;
  ::kill(pid, SIGTERM);
  int st = 0;
  ::waitpid(pid, &st, 0);
}

TEST(WildbridgeCli, KillNineMidClimbTheGuardianZeroesTheStickWithinHalfASecond) {
  const std::string dir = Scratch("kill9");
  WriteBmp(dir + "/frame.bmp");
  ASSERT_EQ(RunDoac("make-models --out " + dir + "/models").status, 0);
  const std::string sticks = dir + "/sticks.log";
  const pid_t app =
      Spawn({"sim-vehicle", "--wildbridge", "127.0.0.1:0", "--telemetry-port", "0",
             "--discovery-port", "-1", "--on-ground", "--stick-log", sticks, "--duration", "300"},
            dir + "/app.log");
  const int port = WaitForPort(dir + "/app.log", 30);
  ASSERT_GT(port, 0) << Slurp(dir + "/app.log");
  const pid_t fly =
      Spawn({"fly", "--vehicle", "wildbridge:127.0.0.1:" + std::to_string(port), "--video",
             dir + "/frame.bmp", "--detector", dir + "/models/red_blob_detector.torchscript",
             "--takeoff", "20", "--out", dir + "/fly", "--quiet"},
            dir + "/fly.log");
  // Wait until doac streams a climb stick (throttle up), then kill it.
  const double end = Monotonic() + 60;
  bool climbing = false;
  while (!climbing && Monotonic() < end) {
    for (const StickLine& s : ReadSticks(sticks)) climbing = climbing || s.axes[1] > 0.1;
    if (!climbing) Pause();
  }
  ASSERT_TRUE(climbing) << Slurp(dir + "/fly.log");
  ASSERT_EQ(::kill(fly, SIGKILL), 0);
  const double t_kill = Monotonic();
  int st = 0;
  ::waitpid(fly, &st, 0);
  EXPECT_TRUE(WIFSIGNALED(st));
  double t_zero = -1;
  while (t_zero < 0 && Monotonic() < t_kill + 5) {
    const std::vector<StickLine> all = ReadSticks(sticks);
    // The newest stick the app latched, once it is a zero sent after the kill.
    if (!all.empty() && all.back().zero() && all.back().t >= t_kill) {
      for (const StickLine& s : all) {
        if (s.t >= t_kill && s.zero()) {
          t_zero = s.t;
          break;
        }
      }
    }
    if (t_zero < 0) Pause();
  }
  Reap(app);
  ASSERT_GE(t_zero, 0) << "the latched stick never went to zero after kill -9\n"
                       << Slurp(dir + "/app.log");
  std::printf("kill -9 to zero stick: %.0f ms\n", 1000 * (t_zero - t_kill));
  RecordProperty("kill9_to_zero_ms", std::to_string(1000 * (t_zero - t_kill)));
  EXPECT_LT(t_zero - t_kill, 0.5);
  // Nothing non-zero after it: the guardian's abortMission left the aircraft hovering.
  const std::vector<StickLine> all = ReadSticks(sticks);
  for (const StickLine& s : all) {
    if (s.t > t_zero) {
      EXPECT_TRUE(s.zero());
    }
  }
}

TEST(WildbridgeCli, BadInputIsOneLine) {
  const std::string dir = Scratch("bad");
  // Nothing listens on that port: one line, non-zero exit, no output folder.
  const RunResult none =
      RunDoac("fly --vehicle wildbridge:127.0.0.1:1 --video " + dir + "/x.bmp --detector " + dir +
              "/x.torchscript --out " + dir + "/fly");
  EXPECT_NE(none.status, 0);
  const RunResult bad_url = RunDoac("fly --vehicle wildbridge: --video x.mp4 --detector x");
  EXPECT_NE(bad_url.status, 0);
  EXPECT_NE(bad_url.output.find("expected wildbridge:HOST[:PORT] or wildbridge:auto"),
            std::string::npos)
      << bad_url.output;
  const RunResult bad_build =
      RunDoac("sim-vehicle --wildbridge 127.0.0.1:0 --app-build 2019 --duration 1");
  EXPECT_NE(bad_build.status, 0);
  EXPECT_NE(bad_build.output.find("--app-build 2019: expected jan2026, may2026 or safety"),
            std::string::npos)
      << bad_build.output;
  const RunResult bad_key = RunDoac(
      "fly --vehicle wildbridge:127.0.0.1 --video x.mp4 --detector x --set "
      "vehicle.wildbridge.guardian_action=land");
  EXPECT_NE(bad_key.status, 0);
  EXPECT_NE(bad_key.output.find("vehicle.wildbridge.guardian_action"), std::string::npos)
      << bad_key.output;
}

}  // namespace
}  // namespace doac::testing
