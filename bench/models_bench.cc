// The model figures of the README's performance table, as Google Benchmark:
//
//   BM_Detector/<path>      YOLO11n at 640 on a 3840x2160 frame (Perceiver::Detect):
//                           frozen, or frozen + optimize_for_inference
//   BM_Pose/<backend>       ViT-S/14 + head on one 224 px crop (Perceiver::ClassifyPoses):
//                           native DINOv2 (.pth), TorchScript (.pt), native int8, bf16
//   BM_Stream/<pipeline>/K  frames/s of detector + pose on 4K frames already in memory,
//                           K crops a frame, serial or split (perception/pipeline.h)
//   BM_TraceVideo/<pipeline> frames/s of the whole trace loop (batch/trace_video.h) on a
//                           4K H.264 clip made at start-up: decode ahead + the pipeline
//
// The models have random weights (perception/fixture_models.h), written into a
// scratch folder at start-up; the stream detectors' output carries K fixed
// boxes so that the pose classifier runs on every frame
// (WriteRandomYolo11WithBoxes).
// The clip pans across the real drone frame in DOAC_AERIAL (default
// ../shared/data/aerial/mixed_herd6.jpg; see its ATTRIBUTION.md) or, when
// that file is missing, across a synthetic gradient.
//
//   build/models_bench --benchmark_filter=Detector --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "batch/trace_video.h"
#include "media/video_source.h"
#include "perception/fixture_models.h"
#include "perception/perceiver.h"
#include "perception/pipeline.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 3840, kH = 2160;

// Model files and the clip, made once per process.
struct Assets {
  std::string dir, detector, pose_pth, pose_pt, clip;
  std::string detector_boxes[3];  // [k]: k fixed boxes (1 or 2)
  std::vector<cv::Mat> frames;    // the clip's frames, decoded
};

cv::Mat BaseImage() {
  const char* env = std::getenv("DOAC_AERIAL");
  const std::string path = env ? env : "../shared/data/aerial/mixed_herd6.jpg";
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (!img.empty()) return img;
  img = cv::Mat(kH * 5 / 4, kW * 5 / 4, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + y) % 256);
    }
  }
  return img;
}

const Assets& Get() {
  static Assets* a = [] {
    auto* as = new Assets;
    char tmpl[] = "/tmp/doac_models_bench_XXXXXX";
    as->dir = mkdtemp(tmpl);
    const std::vector<std::string> names = {"plains_zebra"};
    as->detector = as->dir + "/yolo11n_random.torchscript";
    WriteRandomYolo11(as->detector, 'n', names);
    const std::vector<FixtureBox> boxes = {{250, 300, 120, 80, 0, 0.9f},
                                           {420, 330, 90, 70, 0, 0.8f}};
    for (size_t k = 1; k <= 2; ++k) {
      as->detector_boxes[k] = as->dir + "/yolo11n_boxes" + std::to_string(k) + ".torchscript";
      WriteRandomYolo11WithBoxes(as->detector_boxes[k], 'n', names,
                                 std::vector<FixtureBox>(boxes.begin(), boxes.begin() + k));
    }
    as->pose_pth = as->dir + "/vit.pth";
    WriteRandomVitCheckpoint(as->pose_pth);
    as->pose_pt = as->dir + "/vit.pt";
    WriteRandomVitClassifier(as->pose_pt);
    // A 2 s 30 fps 4K clip panning and zooming across the base image.
    cv::Mat base;
    cv::resize(BaseImage(), base, cv::Size(kW * 5 / 4, kH * 5 / 4));
    as->clip = as->dir + "/clip.mp4";
    cv::VideoWriter w(as->clip, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), 30, cv::Size(kW, kH));
    for (int i = 0; i < 60; ++i) {
      const cv::Rect r(i * 8, i * 4, kW, kH);
      cv::Mat f = base(r).clone();
      w.write(f);
    }
    w.release();
    std::unique_ptr<VideoSource> src = OpenVideoSource(as->clip);
    VideoFrame f;
    while (src->Read(&f)) as->frames.push_back(f.bgr.clone());
    return as;
  }();
  return *a;
}

PerceptionOptions Options(const std::string& detector, const std::string& pose) {
  PerceptionOptions o;
  o.detector_path = detector;
  o.pose_path = pose;
  return o;
}

void BM_Detector(benchmark::State& state, bool optimize) {
  const Assets& a = Get();
  PerceptionOptions o = Options(a.detector, "");
  o.optimize = optimize;
  std::unique_ptr<Perceiver> p = MakePerceiver(o);
  const cv::Mat& frame = a.frames.front();
  for (auto _ : state) benchmark::DoNotOptimize(p->Detect(frame));
  state.counters["threads"] = CpuRuntime().intra_op_threads;
}
BENCHMARK_CAPTURE(BM_Detector, frozen, false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Detector, optimized, true)->Unit(benchmark::kMillisecond)->UseRealTime();

enum class PoseKind { kNative, kTorchScript, kNativeInt8, kNativeBf16 };

void BM_Pose(benchmark::State& state, PoseKind kind) {
  const Assets& a = Get();
  PerceptionOptions o =
      Options(a.detector, kind == PoseKind::kTorchScript ? a.pose_pt : a.pose_pth);
  o.pose_int8 = kind == PoseKind::kNativeInt8;
  o.pose_bf16 = kind == PoseKind::kNativeBf16;
  std::unique_ptr<Perceiver> p = MakePerceiver(o);
  const cv::Mat& frame = a.frames.front();
  const std::vector<Box> boxes = {Box{1140, 720, 1860, 1200}};
  for (auto _ : state) benchmark::DoNotOptimize(p->ClassifyPoses(frame, boxes));
}
BENCHMARK_CAPTURE(BM_Pose, native, PoseKind::kNative)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Pose, torchscript, PoseKind::kTorchScript)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Pose, native_int8, PoseKind::kNativeInt8)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Pose, native_bf16, PoseKind::kNativeBf16)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

PerceptionOptions StreamOptions(const std::string& pipeline, bool int8, int crops) {
  const Assets& a = Get();
  PerceptionOptions o = Options(a.detector_boxes[crops], a.pose_pth);
  o.pipeline = pipeline;
  o.pose_int8 = int8;
  return o;
}

// Frames already decoded: the models' throughput alone.
void BM_Stream(benchmark::State& state, std::string pipeline, bool int8) {
  const Assets& a = Get();
  const PerceptionOptions o = StreamOptions(pipeline, int8, static_cast<int>(state.range(0)));
  std::unique_ptr<Perceiver> p = MakePerceiver(o);
  int64_t frames = 0;
  for (auto _ : state) {
    PerceptionPipeline<int> pipe(p.get(), PipelineFor(o));
    size_t next = 0;
    pipe.StartFeeder([&](int* m, cv::Mat* bgr) {
      if (next == a.frames.size()) return false;
      *m = static_cast<int>(next);
      *bgr = a.frames[next++];
      return true;
    });
    PerceptionPipeline<int>::Item it;
    while (pipe.Pop(&it)) ++frames;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_Stream, serial, std::string("serial"), false)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Stream, split, std::string("split"), false)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Stream, split_int8, std::string("split"), true)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// The whole trace loop on the clip: decoding included.
void BM_TraceVideo(benchmark::State& state, std::string pipeline, bool int8) {
  const Assets& a = Get();
  const PerceptionOptions o = StreamOptions(pipeline, int8, static_cast<int>(state.range(0)));
  std::unique_ptr<Perceiver> p = MakePerceiver(o);
  int64_t frames = 0;
  for (auto _ : state) {
    TraceVideoOptions t;
    t.pipeline = PipelineFor(o);
    frames += TraceVideo(OpenVideoSource(a.clip), *p, a.dir + "/trace.jsonl", t).processed;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_TraceVideo, serial, std::string("serial"), false)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TraceVideo, split, std::string("split"), false)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_TraceVideo, split_int8, std::string("split"), true)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace doac

BENCHMARK_MAIN();
