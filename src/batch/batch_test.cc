#include "batch/batch.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>

#include "batch/trace_video.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "eval/summary.h"
#include "media/trace.h"
#include "media/video_source.h"
#include "perception/fixture_models.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

fs::path Scratch(const std::string& name) {
  const fs::path dir =
      fs::path(testing::TempDir()) / ("batch_test_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A 640x360 MJPG clip of `frames` frames at 10 fps.
std::string WriteClip(const fs::path& path, int frames) {
  fs::create_directories(path.parent_path());
  cv::VideoWriter w(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                    cv::Size(640, 360));
  EXPECT_TRUE(w.isOpened()) << path;
  for (int i = 1; i <= frames; ++i) {
    cv::Mat f(360, 640, CV_8UC3, cv::Scalar(60, 120, 110));
    cv::rectangle(f, cv::Rect(0, 0, 32, 32), cv::Scalar::all(8 * i), cv::FILLED);
    w.write(f);
  }
  w.release();
  return path.string();
}

std::vector<std::string> Names(const std::vector<BatchTask>& tasks) {
  std::vector<std::string> n;
  for (const BatchTask& t : tasks) n.push_back(t.name);
  return n;
}

TEST(ListBatchTasks, FolderIsSearchedRecursivelyWithSidecars) {
  const fs::path dir = Scratch("list");
  WriteFileAtomic((dir / "in" / "day1" / "DJI_0001.MP4").string(), "x");
  WriteFileAtomic((dir / "in" / "day1" / "DJI_0001.SRT").string(), "1\n");
  WriteFileAtomic((dir / "in" / "day2" / "DJI_0001.mp4").string(), "xx");
  WriteFileAtomic((dir / "in" / "day2" / "notes.txt").string(), "not a video");
  WriteFileAtomic((dir / "in" / "b.avi").string(), "xxx");
  WriteFileAtomic((dir / "in" / "day1" / "._DJI_0001.MP4").string(), "macOS fork");
  WriteFileAtomic((dir / "in" / ".trash" / "old.mp4").string(), "x");
  WriteFileAtomic((dir / "in" / "day1" / "DJI_0001.LRV").string(), "proxy");
  const std::vector<BatchTask> tasks = ListBatchTasks((dir / "in").string());
  ASSERT_EQ(tasks.size(), 3u);
  EXPECT_EQ(Names(tasks), (std::vector<std::string>{"b", "DJI_0001", "DJI_0001_2"}));
  EXPECT_EQ(tasks[1].video, fs::canonical(dir / "in" / "day1" / "DJI_0001.MP4").string());
  EXPECT_EQ(tasks[1].srt, fs::canonical(dir / "in" / "day1" / "DJI_0001.SRT").string());
  EXPECT_TRUE(tasks[2].srt.empty());
  EXPECT_EQ(tasks[2].bytes, 2);
}

TEST(ListBatchTasks, ManifestTakesPathsFromItsFolder) {
  const fs::path dir = Scratch("manifest");
  WriteFileAtomic((dir / "v" / "a.mp4").string(), "x");
  WriteFileAtomic((dir / "v" / "c.mov").string(), "x");
  WriteFileAtomic((dir / "list.txt").string(),
                  "# two videos\n\nv/c.mov\n  v/a.mp4  \n" + (dir / "v" / "a.mp4").string() + "\n");
  const std::vector<BatchTask> tasks = ListBatchTasks((dir / "list.txt").string());
  EXPECT_EQ(Names(tasks), (std::vector<std::string>{"a", "c"}));  // listed twice: once

  WriteFileAtomic((dir / "bad.txt").string(), "v/a.mp4\n# x\nv/missing.mp4\n");
  try {
    ListBatchTasks((dir / "bad.txt").string());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "bad.txt").string() + ":3: v/missing.mp4: no such video file");
  }
  fs::create_directories(dir / "empty");
  EXPECT_THROW(ListBatchTasks((dir / "empty").string()), Error);
  EXPECT_THROW(ListBatchTasks((dir / "nowhere").string()), Error);
}

TEST(MeasureBatchTasks, DurationsElseSizeAtTheOthersRate) {
  const fs::path dir = Scratch("measure");
  WriteClip(dir / "in" / "short.avi", 5);
  WriteClip(dir / "in" / "long.avi", 20);
  WriteFileAtomic((dir / "in" / "broken.mp4").string(), std::string(50000, 'z'));
  std::vector<BatchTask> tasks = ListBatchTasks((dir / "in").string());
  MeasureBatchTasks(&tasks);
  std::map<std::string, BatchTask> by;
  for (const BatchTask& t : tasks) by[t.name] = t;
  EXPECT_DOUBLE_EQ(by["short"].duration_s, 0.5);
  EXPECT_DOUBLE_EQ(by["long"].duration_s, 2.0);
  EXPECT_DOUBLE_EQ(by["long"].weight, 2.0);
  EXPECT_EQ(by["broken"].duration_s, -1);
  const double rate = 2.5 / static_cast<double>(by["short"].bytes + by["long"].bytes);
  EXPECT_NEAR(by["broken"].weight, 50000 * rate, 1e-9);
}

TEST(AssignShards, LongestFirstToTheLeastLoadedSameForAnyOrder) {
  std::vector<BatchTask> tasks;
  const std::vector<double> w = {10, 9, 8, 7, 6, 5, 1};
  for (size_t i = 0; i < w.size(); ++i) {
    BatchTask t;
    t.name = "v" + std::to_string(i);
    t.weight = w[i];
    tasks.push_back(t);
  }
  std::vector<BatchTask> a = tasks;
  AssignShards(&a, 3);
  // 10->0, 9->1, 8->2, 7->2 (15), 6->1 (15), 5->0 (15), 1->0.
  std::vector<int> got;
  for (const BatchTask& t : a) got.push_back(t.shard);
  EXPECT_EQ(got, (std::vector<int>{0, 1, 2, 2, 1, 0, 0}));
  std::vector<BatchTask> b = tasks;
  std::shuffle(b.begin(), b.end(), std::mt19937(7));
  AssignShards(&b, 3);
  for (const BatchTask& t : b) EXPECT_EQ(t.shard, a[std::stoi(t.name.substr(1))].shard);
  EXPECT_THROW(AssignShards(&b, 0), Error);
}

const char* FromMap(const std::map<std::string, std::string>& env, const char* v) {
  auto it = env.find(v);
  return it == env.end() ? nullptr : it->second.c_str();
}

BatchShard Resolve(const std::map<std::string, std::string>& env, const std::string& flag = "") {
  return ResolveShard([&](const char* v) { return FromMap(env, v); }, flag);
}

TEST(ResolveShard, ArrayThenProcIdThenFlag) {
  BatchShard s = Resolve({{"SLURM_ARRAY_TASK_ID", "2"},
                          {"SLURM_ARRAY_TASK_COUNT", "4"},
                          {"SLURM_PROCID", "0"},
                          {"SLURM_NTASKS", "3"}},
                         "1/9");
  EXPECT_EQ(s.k, 2);
  EXPECT_EQ(s.n, 4);
  EXPECT_EQ(s.from, "SLURM_ARRAY_TASK_ID");
  // An array 5-11:2 (tasks 5, 7, 9, 11): 9 is the third.
  s = Resolve({{"SLURM_ARRAY_TASK_ID", "9"},
               {"SLURM_ARRAY_TASK_MIN", "5"},
               {"SLURM_ARRAY_TASK_MAX", "11"},
               {"SLURM_ARRAY_TASK_STEP", "2"}});
  EXPECT_EQ(s.k, 2);
  EXPECT_EQ(s.n, 4);
  s = Resolve({{"SLURM_PROCID", "1"}, {"SLURM_NTASKS", "3"}}, "0/2");
  EXPECT_EQ(s.k, 1);
  EXPECT_EQ(s.n, 3);
  EXPECT_EQ(s.from, "SLURM_PROCID");
  // One task (a plain sbatch job): the flag decides.
  s = Resolve({{"SLURM_PROCID", "0"}, {"SLURM_NTASKS", "1"}}, "1/2");
  EXPECT_EQ(s.k, 1);
  EXPECT_EQ(s.n, 2);
  EXPECT_EQ(s.from, "--shard");
  s = Resolve({});
  EXPECT_EQ(s.k, 0);
  EXPECT_EQ(s.n, 1);
  EXPECT_EQ(s.from, "default");
}

TEST(ResolveShard, BadValuesNameTheVariable) {
  auto message = [](const std::map<std::string, std::string>& env, const std::string& flag) {
    try {
      Resolve(env, flag);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({{"SLURM_ARRAY_TASK_ID", "x"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}, ""),
            "SLURM_ARRAY_TASK_ID=x: not a whole number");
  EXPECT_NE(message({{"SLURM_ARRAY_TASK_ID", "1"}}, "").find("SLURM_ARRAY_TASK_COUNT"),
            std::string::npos);
  EXPECT_NE(message({{"SLURM_ARRAY_TASK_ID", "4"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}, "")
                .find("SLURM_ARRAY_TASK_ID=4: not one of 4"),
            std::string::npos);
  EXPECT_NE(message({}, "3/2").find("--shard 3/2"), std::string::npos);
}

// The fixture models: one box in every frame, (220,105)-(420,255) in a
// 640x360 frame, always posed "left": the paper captures at frame 6.
struct Models {
  std::string det, pose;
};
Models WriteModels(const fs::path& dir) {
  Models m{(dir / "det.torchscript").string(), (dir / "pose.pt").string()};
  WriteFixedDetector(m.det, {{160, 160, 100, 75, 0, 0.9f}}, {"zebra"}, 320);
  WriteFixedPoseClassifier(
      m.pose, {0, 0, 0, 5, 0, 0, 0, 0},
      {"front", "front-left", "front-right", "left", "right", "back-left", "back-right", "back"},
      {}, 32);
  return m;
}

BatchOptions Options(const fs::path& dir, const Models& m, int k, int n) {
  BatchOptions o;
  o.input = (dir / "in").string();
  o.out_dir = (dir / "run").string();
  o.replay.perception.detector_path = m.det;
  o.replay.perception.pose_path = m.pose;
  o.replay.perception.warmup = 0;
  o.replay.perception.threads = 1;
  o.shard = {k, n, "test"};
  o.options = {{"detector", m.det}};
  o.log = [](const std::string&) {};
  return o;
}

TEST(RunBatch, ShardsResumeAndMergeLikeOneReplay) {
  const fs::path dir = Scratch("run");
  const Models m = WriteModels(dir);
  std::vector<std::string> videos;
  for (int i = 0; i < 3; ++i) {
    videos.push_back(WriteClip(dir / "in" / ("clip" + std::to_string(i) + ".avi"), 8 + 4 * i));
  }
  WriteFileAtomic((dir / "in" / "corrupt.mp4").string(), std::string(4000, 'z'));

  int done = 0, failed = 0;
  for (int k = 0; k < 2; ++k) {
    const BatchReport r = RunBatch(Options(dir, m, k, 2));
    EXPECT_EQ(r.videos, 4);
    done += r.done;
    failed += r.failed;
  }
  EXPECT_EQ(done, 3);
  EXPECT_EQ(failed, 1);
  const fs::path run = dir / "run";
  for (int i = 0; i < 3; ++i) {
    const fs::path v = run / ("clip" + std::to_string(i));
    for (const char* f : {"trace.jsonl", "events.csv", "summary.csv", "done.json"}) {
      EXPECT_TRUE(fs::is_regular_file(v / f)) << v / f;
    }
    // The whole video was traced (the mission stopped at frame 6).
    EXPECT_EQ(ReadTrace((v / "trace.jsonl").string()).size(), 8u + 4 * i);
  }
  // The corrupt video: only its error, nothing half-made.
  const fs::path bad = run / "corrupt";
  EXPECT_EQ(std::distance(fs::directory_iterator(bad), fs::directory_iterator()), 1);
  const Json err = Json::parse(ReadFile((bad / "failed.json").string()));
  EXPECT_NE(err["error"].get<std::string>().find("corrupt.mp4"), std::string::npos);

  // Merged, the batch equals one single-process replay of the same videos.
  std::string status;
  const std::vector<SummaryRow> merged = CollectSummaries(ExpandBatchRuns({run.string()}, &status));
  EXPECT_EQ(status.substr(status.find(':')),
            ": 4 videos: 3 done, 1 failed, 0 missing\n  failed  corrupt: " +
                err["error"].get<std::string>() + "\n");
  ReplayOptions ro;
  ro.out_dir = (dir / "replay").string();
  ro.perception = Options(dir, m, 0, 1).replay.perception;
  ro.log = [](const std::string&) {};
  Replay(videos, ro);
  const std::vector<SummaryRow> single = CollectSummaries({ro.out_dir});
  // Table 1 is identical. A batch task decodes each whole video for its
  // trace, so it knows the decode counts; the replay of a video stops reading
  // at the paper profile's capture and does not.
  std::vector<SummaryRow> table1 = merged;
  for (SummaryRow& r : table1) {
    EXPECT_EQ(r.frames_decoded, r.frames_expected) << r.video;
    EXPECT_GT(r.frames_decoded, 0) << r.video;
    r.frames_decoded = r.frames_expected = -1;
  }
  EXPECT_EQ(SummaryCsv(table1), SummaryCsv(single));
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_EQ(merged[0].capture_type, "ratio_threshold");
  EXPECT_EQ(merged[0].frame, 6);

  // Rerun: done videos are skipped untouched; a half-done one is redone
  // from scratch; the failed one is tried again.
  const std::string done0 = ReadFile((run / "clip0" / "done.json").string());
  fs::remove(run / "clip2" / "done.json");
  WriteFileAtomic((run / "clip2" / "stray.tmp").string(), "left by a killed task");
  int skipped = 0;
  done = failed = 0;
  for (int k = 0; k < 2; ++k) {
    const BatchReport r = RunBatch(Options(dir, m, k, 2));
    skipped += r.skipped;
    done += r.done;
    failed += r.failed;
  }
  EXPECT_EQ(skipped, 2);
  EXPECT_EQ(done, 1);
  EXPECT_EQ(failed, 1);
  EXPECT_EQ(ReadFile((run / "clip0" / "done.json").string()), done0);
  EXPECT_FALSE(fs::exists(run / "clip2" / "stray.tmp"));
  EXPECT_TRUE(fs::exists(run / "clip2" / "done.json"));
}

TEST(RunBatch, LockedVideoIsLeftToItsOwnerAndOtherOptionsAreRefused) {
  const fs::path dir = Scratch("lock");
  const Models m = WriteModels(dir);
  WriteClip(dir / "in" / "a.avi", 6);
  WriteClip(dir / "in" / "b.avi", 7);
  fs::create_directories(dir / "run" / ".locks");
  const std::string lock = (dir / "run" / ".locks" / "b").string();
  const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // "another process" works on b
  const BatchReport r = RunBatch(Options(dir, m, 0, 1));
  EXPECT_EQ(r.done, 1);
  EXPECT_EQ(r.skipped, 1);
  const BatchStatus s = ReadBatchStatus((dir / "run").string());
  EXPECT_EQ(s.done, std::vector<std::string>{"a"});
  EXPECT_EQ(s.missing, std::vector<std::string>{"b"});
  EXPECT_EQ(s.running, 1);
  ::close(fd);
  EXPECT_EQ(ReadBatchStatus((dir / "run").string()).running, 0);

  BatchOptions other = Options(dir, m, 0, 1);
  other.options["every_n"] = 2;
  try {
    RunBatch(other);
    FAIL() << "expected the run folder to be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("batch.json: this run folder was made with other options "
                                         "(every_n was null, now 2)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "run" / "b" / "done.json"));
}

TEST(RunBatch, BadModelsWriteNothingAndADoneRunNeedsNoModels) {
  const fs::path dir = Scratch("models");
  const Models m = WriteModels(dir);
  WriteClip(dir / "in" / "a.avi", 6);
  BatchOptions bad = Options(dir, m, 0, 1);
  bad.replay.perception.detector_path = (dir / "missing.torchscript").string();
  EXPECT_THROW(RunBatch(bad), Error);
  EXPECT_FALSE(fs::exists(dir / "run"));
  EXPECT_EQ(RunBatch(Options(dir, m, 0, 1)).done, 1);
  fs::remove(m.det);  // everything is done: nothing needs the models
  const BatchReport r = RunBatch(Options(dir, m, 0, 1));
  EXPECT_EQ(r.skipped, 1);
  EXPECT_EQ(r.done, 0);
}

TEST(TraceVideo, EveryNKeepsRealTimestamps) {
  const fs::path dir = Scratch("every_n");
  const Models m = WriteModels(dir);
  const std::string video = WriteClip(dir / "c.avi", 10);
  PerceptionOptions po;
  po.detector_path = m.det;
  po.warmup = 0;
  po.threads = 1;
  const auto perceiver = MakePerceiver(po);
  TraceVideoOptions o;
  o.every_n = 4;
  const TraceVideoStats s =
      TraceVideo(OpenVideoSource(video), *perceiver, (dir / "t.jsonl").string(), o);
  EXPECT_EQ(s.frames_read, 10);
  EXPECT_EQ(s.processed, 3);
  TraceHeader h;
  const std::vector<TraceFrame> frames = ReadTrace((dir / "t.jsonl").string(), &h);
  ASSERT_EQ(frames.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(frames[i].frame, 1 + 4 * static_cast<int64_t>(i));
    EXPECT_NEAR(frames[i].t, 0.4 * i, 1e-9);
    EXPECT_EQ(frames[i].detections.size(), 1u);
  }
  EXPECT_EQ(h.source, video);
  EXPECT_EQ(h.width, 640);
  o.every_n = 0;
  EXPECT_THROW(TraceVideo(OpenVideoSource(video), *perceiver, (dir / "u.jsonl").string(), o),
               Error);
}

// Abuse (issue 26): a detector raising inside forward printed TorchScript's
// traceback (ten lines) without naming the model file.
TEST(TraceVideo, AModelRaisingInForwardEndsWithOneLineNamingIt) {
  const fs::path dir = Scratch("raises");
  const std::string det = (dir / "raises.torchscript").string();
  WriteRaisingDetector(det, {"zebra"}, "boom from the fixture", 320);
  const std::string video = WriteClip(dir / "c.avi", 4);
  for (const std::string mode : {"serial", "split"}) {
    PerceptionOptions po;
    po.detector_path = det;
    po.warmup = 0;
    po.pipeline = mode;
    // float32: bf16 GEMMs (auto on AVX512-BF16 and AMX) round differently
    // with one thread per stage than with every core on one.
    po.precision = "fp32";
    const auto perceiver = MakePerceiver(po);  // loads: its blank-input check passes
    TraceVideoOptions o;
    o.pipeline = PipelineFor(po);
    o.model_files = {po.detector_path, po.pose_path};
    try {
      TraceVideo(OpenVideoSource(video), *perceiver, (dir / (mode + ".jsonl")).string(), o);
      ADD_FAILURE() << mode << ": expected an error";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      EXPECT_EQ(msg.rfind(video + ": frame 1: " + det + ": forward failed: ", 0), 0u) << msg;
      EXPECT_NE(msg.find("boom from the fixture"), std::string::npos) << msg;
      EXPECT_EQ(msg.find("Traceback"), std::string::npos) << msg;
    }
  }
}

TEST(TraceVideo, SplitPipelineWritesWhatSerialWrites) {
  const fs::path dir = Scratch("split");
  const std::string det = (dir / "boxes.torchscript").string();
  WriteFixedDetector(det, {{160, 160, 100, 75, 0, 0.9f}, {60, 200, 40, 30, 0, 0.7f}}, {"zebra"},
                     320);
  const std::string pose = (dir / "vit.pth").string();
  WriteRandomVitCheckpoint(pose, 3, /*depth=*/2);
  const std::string video = WriteClip(dir / "c.avi", 12);
  std::vector<std::vector<TraceFrame>> traces;
  for (const std::string mode : {"serial", "split"}) {
    PerceptionOptions po;
    po.detector_path = det;
    po.pose_path = pose;
    po.warmup = 0;
    po.pipeline = mode;
    // float32: bf16 GEMMs (auto on AVX512-BF16 and AMX) round differently
    // with one thread per stage than with every core on one.
    po.precision = "fp32";
    const auto perceiver = MakePerceiver(po);
    TraceVideoOptions o;
    o.max_frames = 9;
    o.pipeline = PipelineFor(po);
    const std::string out = (dir / (mode + ".jsonl")).string();
    const TraceVideoStats s = TraceVideo(OpenVideoSource(video), *perceiver, out, o);
    EXPECT_EQ(s.processed, 9) << mode;
    traces.push_back(ReadTrace(out));
  }
  ASSERT_EQ(traces[0].size(), 9u);
  ASSERT_EQ(traces[1].size(), 9u);
  for (size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(traces[1][i].frame, static_cast<int64_t>(i) + 1);  // in order
    ASSERT_EQ(traces[0][i].detections.size(), 2u);
    ASSERT_EQ(traces[1][i].detections.size(), 2u);
    for (size_t k = 0; k < 2; ++k) {
      const Detection& a = traces[0][i].detections[k];
      const Detection& b = traces[1][i].detections[k];
      EXPECT_FLOAT_EQ(a.box.x1, b.box.x1);
      EXPECT_FLOAT_EQ(a.box.y2, b.box.y2);
      ASSERT_TRUE(a.pose && b.pose);
      for (int c = 0; c < 8; ++c) EXPECT_NEAR((*a.pose)[c], (*b.pose)[c], 1e-5);
    }
  }
  PerceptionOptions bad;
  bad.pipeline = "parallel";
  try {
    PipelineFor(bad);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--pipeline parallel: expected split or serial");
  }
}

TEST(SbatchScript, ArrayResourcesAndTheExactCommand) {
  SbatchOptions o;
  o.array = 4;
  o.cpus_per_task = 2;
  o.mem = "3G";
  o.time = "0:30:00";
  o.partition = "gpu";
  o.gpu = true;
  o.log_dir = "/runs/a/slurm-logs";
  o.command = {"/opt/doac", "batch", "/data/in", "--out", "/runs/a", "--set", "mission.x=it's"};
  const std::string s = SbatchScript(o);
  for (const char* line :
       {"#!/bin/bash\n", "#SBATCH --array=0-3\n", "#SBATCH --cpus-per-task=2\n",
        "#SBATCH --mem=3G\n", "#SBATCH --time=0:30:00\n", "#SBATCH --partition=gpu\n",
        "#SBATCH --gres=gpu:1\n", "#SBATCH --output=/runs/a/slurm-logs/%A_%a.out\n",
        "\nexec /opt/doac batch /data/in --out /runs/a --set 'mission.x=it'\\''s'\n"}) {
    EXPECT_NE(s.find(line), std::string::npos) << line << " not in\n" << s;
  }
  o.partition.clear();
  o.gpu = false;
  const std::string plain = SbatchScript(o);
  EXPECT_EQ(plain.find("--partition"), std::string::npos);
  EXPECT_EQ(plain.find("--gres"), std::string::npos);
  o.mem = "lots";
  try {
    SbatchScript(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--mem lots: expected a size such as 8000M or 16G");
  }
  o.mem = "3G";
  o.time = "soon";
  EXPECT_THROW(SbatchScript(o), Error);
}

}  // namespace
}  // namespace doac
