#include "perception/yolo_detector.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <opencv2/core.hpp>

#include "core/clock.h"
#include "core/error.h"
#include "perception/model_files.h"
#include "perception/script_util.h"
#include "perception/tiling.h"

namespace doac {
namespace {

std::string Lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

int ResolveClass(const std::string& entry, const std::vector<std::string>& names) {
  for (size_t i = 0; i < names.size(); ++i)
    if (Lower(names[i]) == Lower(entry)) return static_cast<int>(i);
  if (!entry.empty() && std::all_of(entry.begin(), entry.end(), ::isdigit)) {
    const int id = std::stoi(entry);
    if (id < static_cast<int>(names.size())) return id;
  }
  std::string known;
  for (size_t i = 0; i < names.size() && i < 10; ++i) known += (i ? ", " : "") + names[i];
  throw Error("--classes " + entry + ": no such detector class (have " + known +
              (names.size() > 10 ? ", ..." : "") + ")");
}

YoloDetector::YoloDetector(const DetectorOptions& opts, const RuntimeOptions& rt)
    : path_(opts.path), decode_(opts.decode), tiled_(opts.tiled), tile_overlap_(opts.tile_overlap) {
  device_ = ParseDevice(rt.device);
  std::unordered_map<std::string, std::string> extra = {{"config.txt", ""}};
  torch::jit::Module m = LoadScriptModule(path_, rt, &extra);
  YoloMeta meta;
  if (!extra["config.txt"].empty()) meta = ParseYoloConfig(extra["config.txt"], path_);
  if (!meta.task.empty() && meta.task != "detect")
    throw Error(path_ + ": a \"" + meta.task + "\" model, expected a detect model");
  imgsz_ = meta.imgsz > 0 ? meta.imgsz : (opts.fallback_imgsz > 0 ? opts.fallback_imgsz : 640);
  if (imgsz_ % 32 != 0)
    throw Error(path_ + ": input size " + std::to_string(imgsz_) + " is not a multiple of 32");
  names_ = !meta.names.empty() ? meta.names : opts.fallback_names;
  // bf16: weights, buffers and activations in bfloat16 (oneDNN's bf16
  // convolutions; fast with AMX), the input cast on every call.
  if (rt.detector_bf16) {
    m.to(torch::kBFloat16);
    dtype_ = torch::kBFloat16;
  }
  module_ = PrepareOrKeep(std::move(m), rt, path_);
  // Channels-last (NHWC strides): oneDNN's convolutions run on that layout
  // without reordering every layer's input (17 % less time for YOLO11n on
  // one core, docs/models.md); the letterbox writes it directly.
  input_ = torch::full({1, 3, imgsz_, imgsz_}, 114.f / 255.f)
               .contiguous(torch::MemoryFormat::ChannelsLast);
  // Check the output contract on a blank (grey) input, then warm up.
  const torch::Tensor y = RunForward(&module_, input_.to(device_, dtype_), path_);
  anchors_ = YoloAnchorCount(imgsz_);
  const std::string want = "[1, 4+nc, " + std::to_string(anchors_) + "]";
  if (y.dim() != 3 || y.size(0) != 1 || y.size(1) < 5 || y.size(2) != anchors_)
    throw Error(path_ + ": output shape " + ShapeString(y) + ", expected " + want + " for a " +
                std::to_string(imgsz_) +
                " px input (is it an ultralytics detect "
                "export? set the input size with --imgsz)");
  const int nc = static_cast<int>(y.size(1)) - 4;
  if (names_.empty()) {
    for (int i = 0; i < nc; ++i) names_.push_back(std::to_string(i));
  } else if (static_cast<int>(names_.size()) != nc) {
    throw Error(path_ + ": output has " + std::to_string(nc) + " classes but " +
                std::to_string(names_.size()) + " class names were given");
  }
  for (const auto& c : opts.classes) decode_.classes.push_back(ResolveClass(c, names_));
  for (int i = 1; i < rt.warmup; ++i) RunForward(&module_, input_.to(device_, dtype_), path_);
}

std::vector<RawDetection> YoloDetector::DetectOne(const cv::Mat& bgr, double* pre_ms,
                                                  double* fwd_ms, double* nms_ms) {
  auto t0 = std::chrono::steady_clock::now();
  const Letterbox lb = ComputeLetterbox(bgr.cols, bgr.rows, imgsz_);
  LetterboxToChw(bgr, lb, input_.data_ptr<float>(), PixelLayout::kInterleaved);
  const torch::Tensor x =
      device_.is_cpu() && dtype_ == torch::kFloat32 ? input_ : input_.to(device_, dtype_);
  if (pre_ms) *pre_ms += MsSince(t0);
  t0 = std::chrono::steady_clock::now();
  torch::Tensor y = RunForward(&module_, x, path_);
  y = y.to(torch::kCPU, torch::kFloat32).contiguous();
  if (fwd_ms) *fwd_ms += MsSince(t0);
  t0 = std::chrono::steady_clock::now();
  const int nc = static_cast<int>(names_.size());
  if (y.dim() != 3 || y.size(1) != 4 + nc || y.size(2) != anchors_)
    throw Error(path_ + ": output shape changed to " + ShapeString(y));
  std::vector<RawDetection> dets =
      DecodeYolo(y.data_ptr<float>(), nc, static_cast<int>(anchors_), decode_);
  for (auto& d : dets) d.box = lb.ToSource(d.box);
  if (nms_ms) *nms_ms += MsSince(t0);
  return dets;
}

std::vector<RawDetection> YoloDetector::Detect(const cv::Mat& bgr, double* pre_ms, double* fwd_ms,
                                               double* nms_ms) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw Error("detector: expected an 8-bit BGR frame");
  std::vector<RawDetection> all = DetectOne(bgr, pre_ms, fwd_ms, nms_ms);
  if (!tiled_ || (bgr.cols <= imgsz_ && bgr.rows <= imgsz_)) return all;
  for (const TileRect& t : MakeTiles(bgr.cols, bgr.rows, imgsz_, tile_overlap_)) {
    // A view, not a copy: the letterbox reads it directly.
    const cv::Mat tile = bgr(cv::Rect(t.x, t.y, t.w, t.h));
    for (RawDetection d : DetectOne(tile, pre_ms, fwd_ms, nms_ms)) {
      d.box = Box{d.box.x1 + t.x, d.box.y1 + t.y, d.box.x2 + t.x, d.box.y2 + t.y};
      all.push_back(d);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  all = MergeDetections(std::move(all), decode_.iou_threshold, decode_.max_det);
  if (nms_ms) *nms_ms += MsSince(t0);
  return all;
}

}  // namespace doac
