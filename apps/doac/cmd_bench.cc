// doac bench: per-stage latency of the perception pipeline on one image, as
// JSON (min / median / p90 milliseconds over --runs).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "core/config.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "perception/cli_options.h"
#include "perception/perceiver.h"

namespace doac::app {
namespace cmd_bench {

struct BenchArgs {
  PerceptionOptions perception;
  std::string image;
  int runs = 20;
  int pose_crops = 1;
  int width = 3840, height = 2160;
};

Json Summary(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const auto q = [&](double p) {
    const size_t i = static_cast<size_t>(std::min<double>(v.size() - 1, p * (v.size() - 1) + 0.5));
    return v[i];
  };
  const auto r = [](double x) { return std::round(x * 100) / 100; };
  return Json{{"min", r(v.front())}, {"median", r(q(0.5))}, {"p90", r(q(0.9))}};
}

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void RunBench(const BenchArgs& a) {
  if (a.runs < 1) throw Error("--runs: must be >= 1");
  cv::Mat img;
  if (!a.image.empty()) {
    img = cv::imread(a.image, cv::IMREAD_COLOR);
    if (img.empty()) throw Error(a.image + ": cannot read image");
  } else {
    if (a.width < 1 || a.height < 1) throw Error("--width/--height: must be positive");
    // Deterministic noise: a worst case for nothing, a stand-in for a frame.
    img = cv::Mat(a.height, a.width, CV_8UC3);
    cv::RNG rng(1);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  }
  const auto tl = std::chrono::steady_clock::now();
  std::unique_ptr<Perceiver> p = MakePerceiver(a.perception);
  const double load_ms = MsSince(tl);

  std::vector<double> pre, det, nms, pose, total;
  size_t n_det = 0, n_pose = 0;
  for (int i = 0; i < a.runs; ++i) {
    StageTimes t;
    std::vector<Detection> d = p->ProcessTimed(img, &t);
    n_det = d.size();
    // Random-weight detectors find nothing: time the pose stage on centred
    // boxes instead, so crop+pose is always measured for --pose-crops crops.
    size_t with_pose = 0;
    for (const auto& x : d) with_pose += x.pose.has_value();
    if (p->HasPose() && static_cast<int>(with_pose) < a.pose_crops) {
      std::vector<Box> boxes;
      for (int k = 0; k < a.pose_crops; ++k) {
        const float s = std::min(img.cols, img.rows) * (0.3f + 0.05f * (k % 8));
        boxes.push_back(Box{img.cols / 2.f - s / 2, img.rows / 2.f - s / 2, img.cols / 2.f + s / 2,
                            img.rows / 2.f + s / 2});
      }
      const auto tp = std::chrono::steady_clock::now();
      p->ClassifyPoses(img, boxes);
      t.pose_ms = MsSince(tp);
      t.total_ms += t.pose_ms;
      with_pose = boxes.size();
    }
    n_pose = with_pose;
    pre.push_back(t.preprocess_ms);
    det.push_back(t.detector_ms);
    nms.push_back(t.nms_ms);
    pose.push_back(t.pose_ms);
    total.push_back(t.total_ms);
  }
  const char* omp = std::getenv("OMP_WAIT_POLICY");
  const char* spin = std::getenv("GOMP_SPINCOUNT");
  const CpuRuntimeInfo cpu = CpuRuntime();
  Json out = {{"detector", a.perception.detector_path},
              {"pose", a.perception.pose_path},
              {"image", a.image.empty() ? "synthetic" : a.image},
              {"width", img.cols},
              {"height", img.rows},
              {"device", a.perception.device},
              {"threads", a.perception.threads},
              {"intra_op_threads", cpu.intra_op_threads},
              {"cores", cpu.cores},
              {"blas", cpu.blas},
              {"freeze", a.perception.freeze},
              {"optimize", a.perception.optimize},
              {"pose_int8", a.perception.pose_int8},
              {"pose_bf16", a.perception.pose_bf16},
              {"precision", PrecisionJson(p->precision_report())},
              {"omp_wait_policy", omp ? omp : ""},
              {"gomp_spincount", spin ? spin : ""},
              {"tiled", a.perception.tiled},
              {"runs", a.runs},
              {"load_ms", std::round(load_ms)},
              {"detections", n_det},
              {"pose_crops", n_pose},
              {"ms",
               {{"preprocess", Summary(pre)},
                {"detector", Summary(det)},
                {"nms", Summary(nms)},
                {"crop_pose", Summary(pose)},
                {"total", Summary(total)}}}};
  std::printf("%s\n", out.dump(2).c_str());
}

void Setup(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  auto* sub = app.add_subcommand("bench", "Per-stage perception latency as JSON");
  AddPerceptionFlags(sub, &args->perception, /*require_detector=*/true);
  sub->add_option("--image", args->image, "image to run on (default: a synthetic 4K frame)");
  sub->add_option("--runs", args->runs, "timed runs")->capture_default_str()->check(Within(1, 1e6));
  sub->add_option("--pose-crops", args->pose_crops,
                  "crops per run for the pose stage when the detector finds fewer")
      ->capture_default_str()
      ->check(Within(0, 1000));
  sub->add_option("--width", args->width, "synthetic frame width")
      ->capture_default_str()
      ->check(Within(1, 65536));
  sub->add_option("--height", args->height, "synthetic frame height")
      ->capture_default_str()
      ->check(Within(1, 65536));
  sub->callback([args] { RunBench(*args); });
}

}  // namespace cmd_bench

DOAC_COMMAND(bench, cmd_bench::Setup);

}  // namespace doac::app
