#include "perception/perceiver.h"

#include <ATen/Parallel.h>
#include <c10/util/Exception.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <future>
#include <memory>
#include <new>
#include <numeric>
#include <opencv2/core.hpp>

#include "core/clock.h"
#include "core/error.h"
#include "core/sanitize.h"
#include "perception/checkpoint.h"
#include "perception/cpu_features.h"
#include "perception/native_pose.h"
#include "perception/pose_backend.h"
#include "perception/pose_classifier.h"
#include "perception/precision_check.h"
#include "perception/runtime.h"
#include "perception/yolo_detector.h"

namespace doac {
namespace {

using RuntimeFor = std::function<RuntimeOptions(Precision, bool pose, bool warm)>;

// The pose backend at `req` (`pick` under auto, checked against float32 by
// SelectPoseBackend, which fills *report). A native checkpoint is read once
// for both precisions the check needs.
std::unique_ptr<PoseBackend> LoadPose(const std::string& path, Precision req, Precision pick,
                                      bool native, const RuntimeFor& rt_for,
                                      PrecisionReport* report) {
  if (req != Precision::kAuto) {
    report->pose = PrecisionName(pick);
    return LoadPoseBackend(path, rt_for(pick, true, true));
  }
  std::shared_ptr<const VitCheckpoint> ck;
  if (native && pick != Precision::kFp32) {
    ck = std::make_shared<const VitCheckpoint>(LoadVitCheckpoint(path));
  }
  // Loaded cold; only the one kept is warmed up.
  std::unique_ptr<PoseBackend> backend = SelectPoseBackend(
      pick,
      [&](Precision p) {
        const RuntimeOptions r = rt_for(p, true, false);
        return ck ? NativePoseBackendFromCheckpoint(*ck, path, r, {}) : LoadPoseBackend(path, r);
      },
      path, report);
  const RuntimeOptions warm = rt_for(pick, true, true);
  const int s = backend->info().input_size;
  const torch::Tensor probe = torch::zeros({1, 3, s, s}, torch::Device(ParseDevice(warm.device)));
  for (int i = 0; i < warm.warmup; ++i) backend->Logits(probe);
  return backend;
}

class TorchPerceiver : public Perceiver {
 public:
  explicit TorchPerceiver(const PerceptionOptions& o)
      : max_pose_crops_(o.max_pose_crops), sanitizer_("detector " + o.detector_path) {
    if (o.detector_path.empty()) throw Error("--detector: no detector model given");
    RuntimeOptions rt;
    rt.device = o.device;
    rt.threads = o.threads;
    rt.freeze = o.freeze;
    rt.optimize = o.optimize;
    rt.warmup = o.warmup;
    rt.pose_bf16_from_env = false;  // RequestedPrecision reads it
    const Precision req = RequestedPrecision(o);
    const bool on_cpu =
        ParseDevice(rt.device).is_cpu();  // a bad --device fails before any model loads
    ApplyThreads(rt.threads);
    DetectorOptions d;
    d.path = o.detector_path;
    d.fallback_imgsz = o.detector_imgsz;
    d.fallback_names = o.detector_names;
    d.decode.conf_threshold = o.conf_threshold;
    d.decode.iou_threshold = o.iou_threshold;
    d.decode.max_det = o.max_det;
    d.classes = o.classes;
    d.tiled = o.tiled;
    d.tile_overlap = o.tile_overlap;

    // Which precision each model runs in.
    const CpuFeatures& cpu = DetectCpuFeatures();
    report_.requested = PrecisionName(req);
    report_.cpu = cpu.Summary();
    Precision pose_p = req, det_p = req == Precision::kBf16 ? Precision::kBf16 : Precision::kFp32;
    bool native_pose = false;
    if (req == Precision::kAuto) {
      try {
        native_pose = !o.pose_path.empty() && !IsTorchScriptFile(o.pose_path);
      } catch (const Error&) {
        // The loader names the unreadable file below.
      }
      const AutoPrecisionPick pick = AutoPrecision(cpu, on_cpu, native_pose);
      pose_p = pick.pose;
      det_p = pick.detector;
      report_.auto_pose = PrecisionName(pose_p);
      report_.auto_detector = PrecisionName(det_p);
    }
    const RuntimeFor rt_for = [rt](Precision p, bool pose, bool warm) {
      RuntimeOptions r = rt;
      r.pose_bf16 = pose && p == Precision::kBf16;
      r.pose_int8 = pose && p == Precision::kInt8;
      r.detector_bf16 = !pose && p == Precision::kBf16;
      if (!warm) r.warmup = 0;
      return r;
    };
    // The pose model loads (and is checked) on a thread of its own while the
    // detector loads here: loading is mostly single-threaded reading and
    // copying, so on two cores the two overlap.
    PrecisionReport pose_report = report_;
    std::future<std::unique_ptr<PoseBackend>> pose_loading;
    if (!o.pose_path.empty()) {
      pose_loading = std::async(std::launch::async, [&, pose_p, native_pose]() {
        SetThreadIntraOpThreads(rt.threads);
        return LoadPose(o.pose_path, req, pose_p, native_pose, rt_for, &pose_report);
      });
    }
    if (req == Precision::kAuto) {
      detector_ = SelectDetector(
          det_p,
          [&](Precision p) { return std::make_unique<YoloDetector>(d, rt_for(p, false, true)); },
          o.detector_path, &report_);
    } else {
      detector_ = std::make_unique<YoloDetector>(d, rt_for(det_p, false, true));
      report_.detector = PrecisionName(det_p);
    }
    if (pose_loading.valid()) {
      std::unique_ptr<PoseBackend> backend = pose_loading.get();
      report_.pose = pose_report.pose;
      report_.checked = report_.checked || pose_report.checked;
      report_.pose_crops = pose_report.pose_crops;
      report_.pose_agreement = pose_report.pose_agreement;
      report_.check_ms += pose_report.check_ms;
      if (!pose_report.fallback.empty()) {
        report_.fallback += (report_.fallback.empty() ? "" : "; ") + pose_report.fallback;
      }
      pose_ = std::make_unique<PoseClassifier>(std::move(backend), o.pose_path, rt);
    }
    report_.passed = report_.checked && report_.fallback.empty();
  }

  std::vector<Detection> Process(const cv::Mat& bgr) override {
    StageTimes t;
    return ProcessTimed(bgr, &t);
  }

  std::vector<Detection> ProcessTimed(const cv::Mat& bgr, StageTimes* t) override {
    *t = StageTimes{};
    std::vector<Detection> dets = Detect(bgr, t);
    AddPoses(bgr, &dets, t);
    return dets;
  }

  std::vector<Detection> Detect(const cv::Mat& bgr, StageTimes* times) override {
    StageTimes local;
    StageTimes* t = times != nullptr ? times : &local;
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<RawDetection> raw =
        detector_->Detect(bgr, &t->preprocess_ms, &t->detector_ms, &t->nms_ms);
    std::vector<Detection> dets;
    dets.reserve(raw.size());
    for (const auto& r : raw) {
      Detection d;
      d.box = r.box;
      d.conf = r.conf;
      d.cls = r.cls;
      dets.push_back(d);
    }
    // Nothing non-finite or out of range goes further (core/sanitize.h).
    sanitizer_.Clean(&dets, bgr.cols, bgr.rows);
    t->total_ms += MsSince(t0);
    return dets;
  }

  void AddPoses(const cv::Mat& bgr, std::vector<Detection>* dets, StageTimes* times) override {
    if (!pose_ || dets->empty() || max_pose_crops_ <= 0) return;
    const auto tp = std::chrono::steady_clock::now();
    // The largest boxes get a pose (they are the ones a mission approaches).
    std::vector<size_t> order(dets->size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return (*dets)[a].box.area() > (*dets)[b].box.area();
    });
    if (static_cast<int>(order.size()) > max_pose_crops_) order.resize(max_pose_crops_);
    std::vector<Box> boxes;
    for (size_t i : order) boxes.push_back((*dets)[i].box);
    const std::vector<PoseProbs> probs = pose_->Classify(bgr, boxes);
    for (size_t k = 0; k < order.size(); ++k) (*dets)[order[k]].pose = probs[k];
    sanitizer_.Clean(dets, bgr.cols, bgr.rows);  // pose vectors that are not probabilities
    if (times != nullptr) {
      times->pose_ms = MsSince(tp);
      times->total_ms += times->pose_ms;
    }
  }

  std::vector<PoseProbs> ClassifyPoses(const cv::Mat& bgr, const std::vector<Box>& boxes) override {
    if (!pose_) return {};
    return pose_->Classify(bgr, boxes);
  }

  PrecisionReport precision_report() const override { return report_; }
  const std::vector<std::string>& DetClasses() const override { return detector_->names(); }
  bool HasPose() const override { return pose_ != nullptr; }

 private:
  int max_pose_crops_;
  PrecisionReport report_;
  PerceptionSanitizer sanitizer_;  // reports what it dropped once, when the perceiver goes
  std::unique_ptr<YoloDetector> detector_;
  std::unique_ptr<PoseClassifier> pose_;
};

}  // namespace

std::unique_ptr<Perceiver> MakePerceiver(const PerceptionOptions& opts) {
  // Torch's own errors carry a C++ stack trace: keep their first line.
  const std::string what =
      opts.detector_path + (opts.pose_path.empty() ? "" : " / " + opts.pose_path);
  try {
    return std::make_unique<TorchPerceiver>(opts);
  } catch (const c10::Error& e) {
    std::string msg = e.what_without_backtrace();
    msg = msg.substr(0, msg.find('\n'));
    throw Error(what + ": cannot set up the models: " + msg);
  } catch (const std::bad_alloc&) {
    throw Error(what + ": out of memory setting up the models (is the input size too large?)");
  }
}

std::future<std::unique_ptr<Perceiver>> StartLoadingPerceiver(const PerceptionOptions& opts) {
  ApplyThreads(opts.threads);
  return std::async(std::launch::async, [&opts] { return MakePerceiver(opts); });
}

Precision RequestedPrecision(const PerceptionOptions& o) {
  Precision p = ParsePrecision(o.precision);
  if (o.pose_int8 && o.pose_bf16) throw Error("--pose-int8 and --pose-bf16 exclude each other");
  auto spelling = [&](bool on, Precision q, const char* flag) {
    if (!on) return;
    if (p != Precision::kAuto && p != q)
      throw Error(std::string(flag) + " and --precision " + o.precision + " disagree");
    p = q;
  };
  spelling(o.pose_int8, Precision::kInt8, "--pose-int8");
  spelling(o.pose_bf16, Precision::kBf16, "--pose-bf16");
  if (NativeBf16FromEnv()) {
    if (p == Precision::kInt8)
      throw Error("--pose-int8 and --pose-bf16 (or DOAC_NATIVE_BF16=1) exclude each other");
    if (p == Precision::kAuto) p = Precision::kBf16;
  }
  return p;
}

CpuRuntimeInfo CpuRuntime() {
  CpuRuntimeInfo r;
  r.intra_op_threads = at::get_num_threads();
  r.cores = AvailableCores();
  const BlasInfo b = LoadedBlas();
  r.blas = b.name;
  r.blas_shares_omp_pool = b.shares_omp_pool;
  return r;
}

void SetThreadIntraOpThreads(int threads) {
  if (threads <= 0) return;
  // get_num_threads first runs ATen's once-per-thread initialisation, which
  // would otherwise later reset this thread to the process-wide count.
  (void)at::get_num_threads();
  omp_set_num_threads(threads);
}

}  // namespace doac
