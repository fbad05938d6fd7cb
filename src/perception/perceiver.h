// Perception as the rest of doac sees it: a frame in, detections with pose
// probabilities out. Torch stays behind this header (pimpl), so replay, the
// simulator and live flight compile without it.
#ifndef DOAC_PERCEPTION_PERCEIVER_H_
#define DOAC_PERCEPTION_PERCEIVER_H_

#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "core/precision.h"
#include "core/types.h"

namespace cv {
class Mat;
}

namespace doac {

struct PerceptionOptions {
  std::string detector_path;   // ultralytics TorchScript export
  std::string pose_path;       // pose classifier (TorchScript or .pth checkpoint); may be empty
  std::string device = "cpu";  // "cpu" or "cuda[:N]"
  int threads = 0;             // 0 = library default
  float conf_threshold = 0.25f;
  float iou_threshold = 0.7f;
  int max_det = 300;
  std::vector<std::string> classes;  // keep only these class names or ids; empty = all
  bool tiled = false;                // tiled inference for small animals in big frames
  int max_pose_crops = 16;           // pose for at most this many largest boxes per frame
  float tile_overlap = 0.2f;         // with `tiled`: overlap of neighbouring tiles (0..0.9)
  // Fallbacks for detector files whose config.txt lacks a field; a value here
  // is used only when the file does not say (0 / empty = not given).
  int detector_imgsz = 0;                   // input side; default 640
  std::vector<std::string> detector_names;  // class names by id; default "0", "1", ...
  // How a stream of frames runs through the models (perception/pipeline.h):
  // "split" puts the detector and the pose classifier on two threads, each
  // with half the cores; "serial" runs both on one thread with all of them.
  std::string pipeline = "split";
  // Loading path (see docs/models.md for the measurements behind the defaults).
  bool freeze = true;     // torch::jit::freeze
  bool optimize = false;  // torch::jit::optimize_for_inference
  int warmup = 2;         // forward passes at load time
  // Numeric precision of the models (core/precision.h, docs/models.md
  // "Precision"): "auto" picks by the processor's features and keeps the
  // pick only when it agrees with float32 on a fixed check set at load
  // time; "fp32", "bf16" (pose and detector) or "int8" (pose; the detector
  // stays float32) as asked, unchecked.
  std::string precision = "auto";
  // Older spellings: --pose-int8 is --precision int8, --pose-bf16 (and
  // DOAC_NATIVE_BF16=1 under auto) --precision bf16.
  bool pose_int8 = false;
  bool pose_bf16 = false;
};

// Wall-clock milliseconds spent in each stage of one Process call.
struct StageTimes {
  double preprocess_ms = 0;  // letterbox + tensor
  double detector_ms = 0;    // detector forward
  double nms_ms = 0;         // decode + NMS + map back
  double pose_ms = 0;        // crops + pose forward + softmax
  double total_ms = 0;
};

class Perceiver {
 public:
  virtual ~Perceiver() = default;
  // Detects animals in a BGR frame (OpenCV order) and, when a pose model is
  // loaded, classifies the pose of each detection.
  virtual std::vector<Detection> Process(const cv::Mat& bgr) = 0;
  // The same, also reporting per-stage times (for `doac bench`). The default
  // fills only total_ms (inline, so test doubles need not link perception).
  virtual std::vector<Detection> ProcessTimed(const cv::Mat& bgr, StageTimes* times) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Detection> d = Process(bgr);
    *times = StageTimes{};
    times->total_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return d;
  }
  // The two stages of Process, for callers that run them on different
  // threads (perception/pipeline.h). Detect: the detector alone, sanitised
  // detections without poses. AddPoses: poses for the largest
  // PerceptionOptions::max_pose_crops of `dets`, in place. Process(bgr) is
  // Detect then AddPoses. The defaults suit test doubles: Detect is Process,
  // AddPoses does nothing. Times go to `times` when it is not null (Detect
  // fills preprocess/detector/nms, AddPoses pose; each adds to total).
  virtual std::vector<Detection> Detect(const cv::Mat& bgr, StageTimes* times = nullptr) {
    StageTimes t;
    std::vector<Detection> d = ProcessTimed(bgr, &t);
    if (times != nullptr) *times = t;
    return d;
  }
  virtual void AddPoses(const cv::Mat& bgr, std::vector<Detection>* dets,
                        StageTimes* times = nullptr) {
    (void)bgr;
    (void)dets;
    (void)times;
  }
  // Pose probabilities (canonical order) for the given boxes of a BGR frame,
  // all crops in one forward; empty when no pose model is loaded. The
  // reference policy classifies only its chosen target, which this allows.
  virtual std::vector<PoseProbs> ClassifyPoses(const cv::Mat& bgr, const std::vector<Box>& boxes) {
    (void)bgr;
    (void)boxes;
    return {};
  }
  // The precisions the models run in and, under --precision auto, the
  // load-time agreement check (inline default for test doubles).
  virtual PrecisionReport precision_report() const { return PrecisionReport{}; }
  // Detector class names by id.
  virtual const std::vector<std::string>& DetClasses() const = 0;
  virtual bool HasPose() const = 0;
};

// Loads the models once (frozen, optimised, warmed up). Throws doac::Error
// with one line naming the bad file.
std::unique_ptr<Perceiver> MakePerceiver(const PerceptionOptions& opts);

// MakePerceiver on a thread of its own, so that the caller can open its
// video meanwhile (both are mostly one core's work). The intra-op threads
// are set on the calling thread first, as MakePerceiver would. get() gives
// the perceiver or rethrows MakePerceiver's doac::Error; `opts` must outlive
// the future.
std::future<std::unique_ptr<Perceiver>> StartLoadingPerceiver(const PerceptionOptions& opts);

// The precision PerceptionOptions ask for: --precision, or its older
// spellings (--pose-int8, --pose-bf16, DOAC_NATIVE_BF16=1 under auto).
// Throws doac::Error when they contradict each other.
Precision RequestedPrecision(const PerceptionOptions& opts);

// How this process runs the models on the CPU, for benchmarks and logs.
struct CpuRuntimeInfo {
  int intra_op_threads = 0;  // ATen's intra-op threads now
  int cores = 0;             // cores this process may run on
  std::string blas;          // e.g. "OpenBLAS 0.3.21 ... (OpenMP)"
  bool blas_shares_omp_pool = false;
};
CpuRuntimeInfo CpuRuntime();

// Sets the intra-op threads of the calling thread only (its OpenMP
// nthreads), for a thread that runs one stage beside another
// (perception/pipeline.h). 0 leaves the thread as it is.
void SetThreadIntraOpThreads(int threads);

}  // namespace doac

#endif  // DOAC_PERCEPTION_PERCEIVER_H_
