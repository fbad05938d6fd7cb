// Run folders: one writer, summaries that survive kill -9, reruns that merge,
// failed runs that change nothing (eval/run_folder.h), through Replay().
#include "eval/run_folder.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "eval/replay.h"
#include "media/trace.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

fs::path Scratch() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / ("run_folder_" + std::string(info->name()) +
                                                       "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A trace of `frames` frames; from frame 4 one zebra grows until the paper
// profile captures (ratio threshold) at frame 18 when `capture`, else no
// animal at all (the source runs to its end).
std::string WriteTrace(const fs::path& path, int frames, bool capture) {
  TraceHeader h;
  h.width = 1920;
  h.height = 1080;
  h.fps = 30;
  h.det_classes = {{0, "zebra"}};
  TraceWriter w(path.string(), h);
  for (int f = 1; f <= frames; ++f) {
    std::vector<Detection> dets;
    if (capture && f >= 4) {
      const float hh = 6.f * f + 1;
      Detection d;
      d.box = {960 - 0.6f * hh, 540 - hh / 2, 960 + 0.6f * hh, 540 + hh / 2};
      d.conf = 0.8f;
      PoseProbs p{};
      p[static_cast<int>(f <= 6 ? Pose::kFrontLeft : Pose::kLeft)] = 1;
      d.pose = p;
      dets.push_back(d);
    }
    w.Write(f, (f - 1) / 30.0, dets);
  }
  return path.string();
}

std::vector<std::string> ManyTraces(const fs::path& dir, int n, int frames) {
  fs::create_directories(dir);
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "t%03d.jsonl", i);
    out.push_back(WriteTrace(dir / name, frames, false));
  }
  return out;
}

ReplayOptions Quiet(const fs::path& out, std::vector<std::string>* logged = nullptr) {
  ReplayOptions o;
  o.out_dir = out.string();
  o.log = [logged](const std::string& l) {
    if (logged) logged->push_back(l);
  };
  return o;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::set<std::string> Videos(const std::vector<SummaryRow>& rows) {
  std::set<std::string> s;
  for (const auto& r : rows) s.insert(r.video);
  return s;
}

// Forks a child that replays `sources` into `out` and exits.
pid_t StartReplay(const std::vector<std::string>& sources, const fs::path& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    try {
      Replay(sources, Quiet(out));
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  return pid;
}

// Waits (polling, bounded) until `out` holds at least `n` finished sources.
size_t WaitForFinished(const fs::path& out, size_t n) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  size_t have = 0;
  while (std::chrono::steady_clock::now() < until) {
    try {
      have = ListFinishedSources(out.string()).size();
    } catch (const Error&) {
      // A record being renamed into place; look again.
    }
    if (have >= n) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return have;
}

TEST(RunFolder, KillNineMidReplayLosesNoFinishedSource) {
  const fs::path dir = Scratch();
  const auto sources = ManyTraces(dir / "traces", 200, 400);
  const fs::path out = dir / "out";
  const pid_t child = StartReplay(sources, out);
  ASSERT_GT(child, 0);
  const size_t seen = WaitForFinished(out, 20);
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the replay finished before it could be killed";
  ASSERT_GE(seen, 20u);

  // Every source with its own record is finished and whole, and summarize
  // reports exactly those.
  const auto finished = ListFinishedSources(out.string());
  ASSERT_GE(finished.size(), seen);
  ASSERT_LT(finished.size(), 200u);
  for (const auto& f : finished) {
    const std::string events = ReadFile((fs::path(f.dir) / "events.csv").string());
    EXPECT_EQ(std::count(events.begin(), events.end(), '\n'), 401) << f.dir;
    EXPECT_EQ(f.row.frame, 400);
  }
  const auto rows = CollectSummaries({out.string()});
  std::set<std::string> want;
  for (const auto& f : finished) want.insert(f.row.video);
  EXPECT_EQ(Videos(rows), want);
  // summary.csv itself was kept up to date (at most the source being
  // recorded when the kill came is missing from it).
  const auto summary = ReadSummaryCsv((out / "summary.csv").string());
  EXPECT_GE(summary.size() + 1, finished.size());

  // The next run into the folder is not refused (the kernel dropped the
  // lock), adds the rest and keeps what was finished.
  Replay(sources, Quiet(out));
  EXPECT_EQ(CollectSummaries({out.string()}).size(), 200u);
  EXPECT_EQ(ReadSummaryCsv((out / "summary.csv").string()).size(), 200u);
}

TEST(RunFolder, SecondConcurrentReplayIsRefused) {
  const fs::path dir = Scratch();
  const auto sources = ManyTraces(dir / "traces", 200, 400);
  const auto others = ManyTraces(dir / "others", 2, 10);
  const fs::path out = dir / "out";
  const pid_t child = StartReplay(sources, out);
  ASSERT_GT(child, 0);
  ASSERT_GE(WaitForFinished(out, 1), 1u);
  const std::string err = ErrorOf([&] { Replay(others, Quiet(out)); });
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_EQ(
      err, "--out " + out.string() + ": another doac process (pid " + std::to_string(child) +
               " on " +
               [] {
                 char h[256] = {};
                 ::gethostname(h, sizeof h - 1);
                 return std::string(h);
               }() +
               ") is writing this folder; wait for it to finish or choose another --out");
  EXPECT_FALSE(fs::exists(out / "t000_2"));
  for (const auto& r : CollectSummaries({out.string()})) EXPECT_EQ(r.video[0], 't') << r.video;
}

TEST(RunFolder, ShardsOfOneSplitShareAFolderButEachShardHasOneWriter) {
  const fs::path dir = Scratch();
  RunFolderOptions a;
  a.dir = (dir / "out").string();
  a.shard_k = 0;
  a.shard_n = 2;
  RunFolder shard0(a);
  RunFolderOptions b = a;
  b.shard_k = 1;
  RunFolder shard1(b);  // a different shard: fine
  EXPECT_NE(ErrorOf([&] { RunFolder again(a); }).find("is writing shard shard-0-of-2"),
            std::string::npos);
  RunFolderOptions whole = a;
  whole.shard_n = 1;
  EXPECT_NE(ErrorOf([&] { RunFolder all(whole); }).find("is writing this folder"),
            std::string::npos);
}

TEST(RunFolder, RerunsAddAndReplaceNeverDrop) {
  const fs::path dir = Scratch();
  const std::string a = WriteTrace(dir / "A.jsonl", 40, true);
  const std::string b = WriteTrace(dir / "B.jsonl", 30, false);
  const std::string c = WriteTrace(dir / "C.jsonl", 25, false);
  const fs::path out = dir / "out";
  Replay({a, b}, Quiet(out));
  Replay({c}, Quiet(out));
  auto rows = ReadSummaryCsv((out / "summary.csv").string());
  ASSERT_EQ(Videos(rows), (std::set<std::string>{"A", "B", "C"}));
  // A again, now with a capture rule it never meets: its row is replaced.
  ReplayOptions o = Quiet(out);
  o.config["mission"]["paper"]["ratio"] = 0.99;
  Replay({a}, o);
  rows = ReadSummaryCsv((out / "summary.csv").string());
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].video, "A");
  EXPECT_NE(rows[0].capture_type, "ratio_threshold");
  EXPECT_EQ(rows[1].video, "B");
  EXPECT_EQ(rows[1].frame, 30);
  EXPECT_EQ(CollectSummaries({out.string()}).size(), 3u);
}

std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[e.path().string()] = ReadFile(e.path().string());
  }
  return files;
}

TEST(RunFolder, RunThatFailsAtOnceChangesNothing) {
  const fs::path dir = Scratch();
  const std::string a = WriteTrace(dir / "A.jsonl", 40, true);
  const fs::path out = dir / "out";
  Replay({a}, Quiet(out));
  const auto before = Snapshot(out);
  ASSERT_TRUE(before.count((out / "summary.csv").string()));

  ReplayOptions bad = Quiet(out);
  bad.profile = "bogus";
  EXPECT_EQ(ErrorOf([&] { Replay({a}, bad); }),
            "--profile bogus: unknown mission profile (expected paper, orbit, hover or track)");
  // A video without a detector (the mistyped --detector case) and a model
  // that does not exist are named once, before anything is touched.
  WriteFileAtomic((dir / "clip.mp4").string(), "not really a video");
  EXPECT_NE(ErrorOf([&] {
              Replay({a, (dir / "clip.mp4").string()}, Quiet(out));
            }).find("clip.mp4: replaying a video needs --detector"),
            std::string::npos);
  ReplayOptions typo = Quiet(out);
  typo.perception.detector_path = (dir / "yolo11m.ptt").string();
  EXPECT_NE(ErrorOf([&] {
              Replay({a, (dir / "clip.mp4").string()}, typo);
            }).find("yolo11m.ptt"),
            std::string::npos);
  EXPECT_EQ(Snapshot(out), before);

  // A source that fails before it writes anything keeps its earlier result.
  const std::string broken = (dir / "A2" / "A.jsonl").string();
  WriteFileAtomic(broken, "{\"doac_trace\": 1}\n");  // no frame size, no video
  EXPECT_NE(ErrorOf([&] { Replay({broken}, Quiet(out)); }).find("no frame size"),
            std::string::npos);
  EXPECT_EQ(Snapshot(out), before);

  // A run into a new folder that fails at once leaves no folder behind.
  EXPECT_NE(ErrorOf([&] { Replay({broken}, Quiet(dir / "fresh")); }), "");
  EXPECT_FALSE(fs::exists(dir / "fresh"));
}

TEST(RunFolder, OutputThatIsAnInputIsRefused) {
  const fs::path dir = Scratch();
  const std::string a = WriteTrace(dir / "A.jsonl", 10, false);
  EXPECT_EQ(ErrorOf([&] { Replay({a}, Quiet(a)); }),
            "--out " + a + ": is the input " + a +
                "; writing there would destroy it (choose another output path)");
  EXPECT_EQ(ReadFile(a).substr(0, 14), "{\"det_classes\"");
  // A folder of traces as its own output folder.
  fs::create_directories(dir / "traces");
  WriteTrace(dir / "traces" / "B.jsonl", 10, false);
  EXPECT_NE(ErrorOf([&] {
              Replay({(dir / "traces").string()}, Quiet(dir / "traces"));
            }).find("is the input"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "traces" / "B"));
}

TEST(RunFolder, FolderOfTracesReplaysItsTraces) {
  const fs::path dir = Scratch();
  ManyTraces(dir / "traces", 3, 12);
  const auto results = Replay({(dir / "traces").string()}, Quiet(dir / "out"));
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[2].name, "t002");
  EXPECT_EQ(results[2].frames, 12);
}

TEST(RunFolder, StaleTempsOfDeadProcessesAreRemovedAtStart) {
  const fs::path dir = Scratch();
  const std::string a = WriteTrace(dir / "A.jsonl", 10, false);
  const fs::path out = dir / "out";
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const fs::path stale =
      out / "A" / "captures" / ("capture_000012.jpg.tmp." + std::to_string(dead) + ".3");
  WriteFileAtomic(stale.string(), "half a jpeg");
  std::vector<std::string> logged;
  Replay({a}, Quiet(out, &logged));
  EXPECT_FALSE(fs::exists(stale));
  ASSERT_FALSE(logged.empty());
  EXPECT_EQ(logged[0], "--out " + out.string() +
                           ": removed 1 temp file left by processes that died mid-write");
}

TEST(RunFolder, TraceWithNanAndTornLastLineReplays) {
  const fs::path dir = Scratch();
  // What older doac wrote for a detector that output NaN, then a write that
  // was cut off. The NaN box and the inverted one are bigger than the real
  // zebra: neither may become the target.
  std::string text =
      "{\"doac_trace\": 1, \"width\": 1920, \"height\": 1080, \"fps\": 30, "
      "\"det_classes\": {\"0\": \"zebra\"}}\n";
  for (int f = 1; f <= 20; ++f) {
    text += "{\"frame\": " + std::to_string(f) + ", \"detections\": [" +
            "{\"xyxy\": [-nan, 0, 1900, 1000], \"conf\": 0.9, \"cls\": 0}, " +
            "{\"xyxy\": [1900, 1000, 10, 10], \"conf\": 0.9, \"cls\": 0}, " +
            "{\"xyxy\": [900, 500, 960, 550], \"conf\": 0.8, \"cls\": 0, \"pose\": [0, 0, 0, 0, "
            "0, 0, 0, 1]}]}\n";
  }
  text += "{\"frame\": 21, \"detections\": [{\"xyxy\": [900, 5";
  const std::string trace = (dir / "N.jsonl").string();
  WriteFileAtomic(trace, text);
  // The trace reader's warnings go through the replay's log.
  std::vector<std::string> logged;
  const auto results = Replay({trace}, Quiet(dir / "out", &logged));
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].frames, 20);
  const std::string events = ReadFile((dir / "out" / "N" / "events.csv").string());
  EXPECT_EQ(events.find("nan"), std::string::npos);
  EXPECT_NE(events.find(",900,500,960,550,"), std::string::npos) << events.substr(0, 400);
  int torn = 0, dropped = 0;
  for (const auto& l : logged) {
    torn += l.find("N.jsonl:22: torn last line") != std::string::npos;
    dropped += l.find(
                   "N.jsonl: dropped 40 detections (20 inverted or empty box, 20 non-finite "
                   "box)") != std::string::npos;
  }
  EXPECT_EQ(torn, 1);
  EXPECT_EQ(dropped, 1);
}

}  // namespace
}  // namespace doac
