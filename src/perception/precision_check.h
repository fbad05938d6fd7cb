// `--precision auto`'s load-time check: the picked precision against
// float32 on a fixed, built-in set of inputs (synthetic animal crops for the
// pose model, synthetic frames for the detector, drawn from fixed seeds so
// that the check gives the same result every time). The picked path is kept
// only when top-1 pose agreement is at least kPrecisionMinPoseAgreement and
// the detector finds the same number of boxes with every matched pair at
// IoU >= kPrecisionMinBoxIou; otherwise float32, with one line on stderr.
// Internal to src/perception (pulls in torch).
#ifndef DOAC_PERCEPTION_PRECISION_CHECK_H_
#define DOAC_PERCEPTION_PRECISION_CHECK_H_

#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/precision.h"
#include "perception/pose_backend.h"
#include "perception/yolo_decode.h"

namespace doac {

class YoloDetector;

// Check set sizes: a crop through the ViT-S/14 costs ~4x less at 112 px
// than at 224 px, and the set runs once per precision.
constexpr int kPrecisionCheckCrops = 16;
constexpr int kPrecisionCheckCropSize = 112;  // 8x8 patches of 14 px
constexpr int kPrecisionCheckFrames = 2;

// `n` synthetic animal crops (BGR, size x size): grass, a striped body, a
// head and legs, at fixed random places from a fixed seed. The same pixels
// every call.
std::vector<cv::Mat> PrecisionCheckCrops(int n, int size);
// `n` synthetic frames (BGR, width x height) with a few animals each, some
// of them red (what the test detectors box).
std::vector<cv::Mat> PrecisionCheckFrames(int n, int width, int height);
// The crops as one normalised float32 batch [n, 3, size, size] for `info`.
torch::Tensor PoseCheckBatch(const PoseModelInfo& info, int n, int size);

// Share of rows whose arg-max agrees, a and b [N, K].
double Top1Agreement(const torch::Tensor& a, const torch::Tensor& b);

// Box agreement of two detectors on the same frames: every frame the same
// count, each float32 box matched greedily to its best-IoU candidate box.
struct BoxAgreement {
  bool agree = true;
  int boxes = 0;        // float32 boxes over all frames
  double min_iou = -1;  // smallest matched IoU; -1 when there were no boxes
  std::string why;      // the first disagreement, "" when they agree
};
BoxAgreement CompareBoxes(const std::vector<std::vector<RawDetection>>& ref,
                          const std::vector<std::vector<RawDetection>>& cand);

// The pose backend `auto` runs: with `pick` float32 just load(kFp32);
// otherwise load(pick) and load(kFp32), run the check crops through both and
// keep the candidate when it agrees, else the float32 one (one line on
// stderr naming `what`). Fills the pose fields of *report (checked, passed,
// pose_crops, pose_agreement, check_ms, fallback). `load` loads the model at
// a precision.
using PoseLoader = std::function<std::unique_ptr<PoseBackend>(Precision)>;
std::unique_ptr<PoseBackend> SelectPoseBackend(Precision pick, const PoseLoader& load,
                                               const std::string& what, PrecisionReport* report);

// The same for the detector, on PrecisionCheckFrames at the detector's input
// size (the detector's own confidence threshold and NMS).
using DetectorLoader = std::function<std::unique_ptr<YoloDetector>(Precision)>;
std::unique_ptr<YoloDetector> SelectDetector(Precision pick, const DetectorLoader& load,
                                             const std::string& what, PrecisionReport* report);

}  // namespace doac

#endif  // DOAC_PERCEPTION_PRECISION_CHECK_H_
