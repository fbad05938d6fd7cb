#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>

#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

fs::path Scratch() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / ("atomic_file_" + std::string(info->name()) +
                                                       "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(LineWriter, WriteErrorCutsBackToTheLastCompleteLineAndStops) {
  const std::string path = (Scratch() / "events.csv").string();
  int calls = 0;
  LineWriterOptions o;
  // The third line finds the disk full after 4 of its bytes.
  o.write = [&](int fd, const void* data, size_t n) -> ssize_t {
    if (++calls == 3) {
      const ssize_t part = ::write(fd, data, 4);
      (void)part;
      return 4;
    }
    if (calls == 4) {
      errno = ENOSPC;
      return -1;
    }
    return ::write(fd, data, n);
  };
  LineWriter w(path, "a,b,c", o);
  w.WriteLine("1,2,3");
  const std::string err = ErrorOf([&] { w.WriteLine("4,5,6-and-more"); });
  EXPECT_EQ(err, path +
                     ": write failed (No space left on device); kept its 2 complete lines and "
                     "stopped");
  EXPECT_EQ(ReadFile(path), "a,b,c\n1,2,3\n");  // the torn "4,5," is gone
  EXPECT_EQ(w.lines(), 2);
  EXPECT_EQ(ErrorOf([&] { w.WriteLine("7,8,9"); }), err);  // stays stopped
  w.Close();
  EXPECT_EQ(ReadFile(path), "a,b,c\n1,2,3\n");
}

TEST(LineWriter, FullDeviceIsOneClearLine) {
  const std::string err = ErrorOf([] { LineWriter w("/dev/full", "header"); });
  EXPECT_EQ(err,
            "/dev/full: write failed (No space left on device); kept its 0 complete lines and "
            "stopped");
}

// A real short write from the kernel: a file size limit (what a full disk
// does to the last write) in a child process.
TEST(LineWriter, KernelFileSizeLimitLeavesOnlyWholeLines) {
  const std::string path = (Scratch() / "log.jsonl").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim {
      100, 100
    };
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try {
      LineWriter w(path);
      for (int i = 0; i < 100; ++i) w.WriteLine("{\"frame\": " + std::to_string(i) + "}");
    } catch (const Error& e) {
      ::_exit(std::string(e.what()).find("write failed (File too large)") != std::string::npos ? 3
                                                                                               : 4);
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  const std::string text = ReadFile(path);
  ASSERT_FALSE(text.empty());
  EXPECT_LE(text.size(), 100u);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.size() % std::string("{\"frame\": 0}\n").size(), 0u) << text;
}

pid_t DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

std::string Host() {
  char buf[256] = {};
  ::gethostname(buf, sizeof buf - 1);
  std::string h = buf;
  for (char& c : h) {
    if (c == '.') c = '_';
  }
  return h;
}

TEST(RemoveStaleTemps, RemovesOnlyTempsOfDeadProcessesOnThisHost) {
  const fs::path dir = Scratch();
  const std::string dead = std::to_string(DeadPid());
  const std::string me = std::to_string(::getpid());
  fs::create_directories(dir / "src" / "captures");
  const std::vector<std::string> stale = {
      "summary.csv.tmp." + dead + ".0",  // older doac
      "src/captures/capture_000012.jpg.tmp." + Host() + "." + dead + ".7",
  };
  const std::vector<std::string> kept = {
      "src/captures/capture_000013.jpg.tmp." + me + ".1",              // alive: this process
      "src/captures/capture_000014.jpg.tmp.otherhost." + dead + ".2",  // another machine
      "src/captures/capture_000012.jpg",
      "notes.tmp.txt",
  };
  for (const auto& f : stale) WriteFileAtomic((dir / f).string(), "x");
  for (const auto& f : kept) WriteFileAtomic((dir / f).string(), "x");
  EXPECT_EQ(RemoveStaleTemps(dir.string()), 2);
  for (const auto& f : stale) EXPECT_FALSE(fs::exists(dir / f)) << f;
  for (const auto& f : kept) EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_EQ(RemoveStaleTemps((dir / "missing").string()), 0);
}

TEST(WriteFileAtomic, LeavesNoTempBehind) {
  const fs::path dir = Scratch();
  WriteFileAtomic((dir / "a" / "b.json").string(), "{}");
  EXPECT_EQ(ReadFile((dir / "a" / "b.json").string()), "{}");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "a")) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(RefuseOverwritingInput, SameFileByAnyNameIsRefused) {
  const fs::path dir = Scratch();
  const std::string video = (dir / "V.mp4").string();
  WriteFileAtomic(video, "video");
  fs::create_symlink(video, dir / "link.mp4");
  fs::create_directories(dir / "sub");
  for (const std::string& out :
       {video, (dir / "link.mp4").string(), (dir / "sub" / ".." / "V.mp4").string()}) {
    const std::string err = ErrorOf([&] { RefuseOverwritingInput(out, {"x.srt", video}, "-o"); });
    EXPECT_EQ(err, "-o " + out + ": is the input " + video +
                       "; writing there would destroy it (choose another output path)");
  }
  EXPECT_EQ(ErrorOf([&] { RefuseOverwritingInput((dir / "V.jsonl").string(), {video}, "-o"); }),
            "");
  EXPECT_EQ(ReadFile(video), "video");
}

}  // namespace
}  // namespace doac
