// The messages of issue 12 as a user meets them: build/doac run as a child
// process, every error one line naming the file, flag or key.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/videoio.hpp>

#include "core/atomic_file.h"
#include "media/trace.h"
#include "perception/fixture_models.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

class CliMessages : public ::testing::Test {
 protected:
  void SetUp() override {
    doac_ = (fs::path(DOAC_BINARY_DIR) / "doac").string();
    ASSERT_TRUE(fs::exists(doac_)) << doac_ << " is missing: build the doac target first";
    dir_ = fs::path(testing::TempDir()) /
           ("cli_messages_" +
            std::string(testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // Runs doac with `args` (shell words) in the scratch folder; returns the
  // exit status and leaves stderr in err_.
  int Doac(const std::string& args) {
    const std::string err_file = (dir_ / "stderr.txt").string();
    const std::string cmd =
        "cd " + dir_.string() + " && " + doac_ + " " + args + " >/dev/null 2>" + err_file;
    const int rc = std::system(cmd.c_str());
    err_ = ReadFile(err_file);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  }
  // The one line of stderr (fails the test when there are more).
  std::string OneLine() {
    EXPECT_EQ(std::count(err_.begin(), err_.end(), '\n'), 1) << err_;
    return err_.substr(0, err_.find('\n'));
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }

  std::string doac_, err_;
  fs::path dir_;
};

TEST_F(CliMessages, SimFlagsAreNamed) {
  EXPECT_NE(Doac("sim --policy bogus --no-outputs"), 0);
  EXPECT_EQ(OneLine(),
            "doac: error: --policy bogus: unknown policy (expected hover, track, paper or orbit)");
  EXPECT_NE(Doac("sim --episodes 2000000000 --no-outputs"), 0);
  EXPECT_EQ(OneLine(), "doac: error: --episodes: 2000000000 is outside [1, 1e+06]") << err_;
}

// A chaos flight needs a simulated drone with fault hooks behind a real
// link: one line naming --chaos, exit 2, no output folder.
TEST_F(CliMessages, SimChaosNeedsALinkWithFaultHooks) {
  for (const std::string link : {"inproc", "wildbridge"}) {
    EXPECT_EQ(Doac("sim --link " + link + " --chaos 1 --duration 60 --out o"), 2) << link;
    EXPECT_EQ(OneLine(), "doac: error: --chaos: needs --link mavlink or --link arsdk (--link " +
                             link + " has no fault hooks)");
    EXPECT_FALSE(fs::exists(P("o"))) << link;
  }
}

// A file size limit makes the kernel fail writes the way a full disk does.
TEST_F(CliMessages, SimOnAFullDiskStopsWithWholeLinesAndOneMessage) {
  const std::string err_file = P("stderr.txt");
  const std::string cmd = "cd " + dir_.string() + " && bash -c \"trap '' XFSZ; ulimit -f 16; " +
                          doac_ + " sim --scenario single --episodes 1 --out o\" >/dev/null 2>" +
                          err_file;
  const int rc = std::system(cmd.c_str());
  err_ = ReadFile(err_file);
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 2) << rc;
  const std::string line = OneLine();
  EXPECT_EQ(line.rfind("doac: error: o/events.csv: write failed (File too large); kept its ", 0),
            0u)
      << line;
  const std::string events = ReadFile(P("o/events.csv"));
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back(), '\n');
  size_t start = 0;
  int rows = 0;
  while (start < events.size()) {
    const size_t end = events.find('\n', start);
    const std::string row = events.substr(start, end - start);
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), 21) << "row " << rows << ": " << row;
    start = end + 1;
    ++rows;
  }
  EXPECT_NE(line.find("kept its " + std::to_string(rows) + " complete lines"), std::string::npos)
      << line;
}

TEST_F(CliMessages, TraceRefusesDevicesAndItsOwnInput) {
  WriteFixedDetector(P("det.pt"), {{320, 320, 100, 80, 0, 0.9f}}, {"zebra"}, 64);
  // fp32: under auto a bf16 detector's check may print its own line first (AMX).
  EXPECT_NE(Doac("trace /dev/zero -o t.jsonl --detector det.pt --precision fp32"), 0);
  EXPECT_EQ(OneLine(), "doac: error: /dev/zero: is a character device, not a video file");
  {
    cv::VideoWriter w(P("V.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                      cv::Size(64, 48));
    for (int i = 0; i < 3; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 90, 0)));
  }
  const std::string before = ReadFile(P("V.avi"));
  EXPECT_NE(Doac("trace V.avi -o V.avi --detector det.pt"), 0);
  EXPECT_EQ(OneLine(),
            "doac: error: -o/--out V.avi: is the input V.avi; writing there would "
            "destroy it (choose another output path)");
  EXPECT_EQ(ReadFile(P("V.avi")), before);
}

TEST_F(CliMessages, FolderOfTracesReplaysAndSummarizeReadsFinishedSources) {
  fs::create_directories(dir_ / "traces");
  for (const char* name : {"a", "b"}) {
    TraceHeader h;
    h.width = 640;
    h.height = 480;
    h.fps = 10;
    TraceWriter w(P(std::string("traces/") + name + ".jsonl"), h);
    for (int f = 1; f <= 5; ++f) w.Write(f, (f - 1) / 10.0, {});
  }
  EXPECT_EQ(Doac("replay traces --out out"), 0) << err_;
  fs::remove(dir_ / "out" / "summary.csv");  // as if killed before its first update
  EXPECT_EQ(Doac("summarize out"), 0) << err_;
  EXPECT_NE(Doac("summarize out --csv out/a/summary-row.csv"), 0);
  EXPECT_EQ(OneLine(),
            "doac: error: --csv out/a/summary-row.csv: is the input "
            "out/a/summary-row.csv; writing there would destroy it (choose another "
            "output path)");
  EXPECT_EQ(Doac("summarize missing"), 2);
  EXPECT_EQ(OneLine(), "doac: error: missing: no such file or folder");
}

}  // namespace
}  // namespace doac
