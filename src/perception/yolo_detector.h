// The YOLO11 detector: an ultralytics TorchScript export run through libtorch.
// Internal to src/perception (pulls in torch); the rest of doac uses
// perceiver.h.
#ifndef DOAC_PERCEPTION_YOLO_DETECTOR_H_
#define DOAC_PERCEPTION_YOLO_DETECTOR_H_

#include <torch/script.h>

#include <string>
#include <vector>

#include "perception/letterbox.h"
#include "perception/runtime.h"
#include "perception/yolo_decode.h"

namespace cv {
class Mat;
}

namespace doac {

struct DetectorOptions {
  std::string path;
  int fallback_imgsz = 0;                   // used when config.txt has no imgsz
  std::vector<std::string> fallback_names;  // used when config.txt has no names
  DecodeOptions decode;
  std::vector<std::string> classes;  // names or ids to keep; empty = all
  bool tiled = false;
  float tile_overlap = 0.2f;
};

class YoloDetector {
 public:
  // Loads, checks the output shape on a blank image, prepares and warms up.
  // Throws doac::Error naming the file.
  YoloDetector(const DetectorOptions& opts, const RuntimeOptions& rt);

  const std::vector<std::string>& names() const { return names_; }
  int imgsz() const { return imgsz_; }

  // Detections in frame pixels, sorted by confidence. `times` (optional)
  // accumulates preprocess_ms / detector_ms / nms_ms.
  std::vector<RawDetection> Detect(const cv::Mat& bgr, double* pre_ms = nullptr,
                                   double* fwd_ms = nullptr, double* nms_ms = nullptr);

 private:
  std::vector<RawDetection> DetectOne(const cv::Mat& bgr, double* pre_ms, double* fwd_ms,
                                      double* nms_ms);

  std::string path_;
  torch::jit::Module module_;
  torch::Device device_{torch::kCPU};
  std::vector<std::string> names_;
  int imgsz_ = 640;
  int64_t anchors_ = 0;
  DecodeOptions decode_;
  bool tiled_ = false;
  float tile_overlap_ = 0.2f;
  torch::Tensor input_;  // reused [1,3,S,S] CPU buffer
  torch::ScalarType dtype_ =
      torch::kFloat32;  // what the module runs in (RuntimeOptions::detector_bf16)
};

// Resolves a --classes entry (name, case-insensitive, or id) to an id.
// Throws doac::Error naming the entry when no class matches.
int ResolveClass(const std::string& entry, const std::vector<std::string>& names);

}  // namespace doac

#endif  // DOAC_PERCEPTION_YOLO_DETECTOR_H_
