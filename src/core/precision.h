// Numeric precision the models run in (`--precision auto|fp32|bf16|int8`),
// and the record of what `auto` chose and why: written into `doac bench`
// output, trace headers, capture records and batch summaries. Torch-free.
#ifndef DOAC_CORE_PRECISION_H_
#define DOAC_CORE_PRECISION_H_

#include <string>

#include "core/config.h"

namespace doac {

enum class Precision { kAuto, kFp32, kBf16, kInt8 };

// "auto", "fp32", "bf16", "int8".
const char* PrecisionName(Precision p);
// The inverse of PrecisionName; throws doac::Error "--precision X: ..." for
// anything else.
Precision ParsePrecision(const std::string& name);

// What the models of one perceiver run in. `pose` and `detector` are the
// precisions in use (PrecisionName; "" for a model that is not loaded).
struct PrecisionReport {
  std::string requested = "fp32";  // the --precision asked for ("auto" by default)
  std::string pose;                // precision the pose model runs in; "" = no pose model
  std::string detector;            // precision the detector runs in; "" = no detector
  std::string cpu;                 // the processor features auto looked at, "avx2 avx512f ..."
  // What auto picked from the processor's features, before the check.
  std::string auto_pose, auto_detector;
  // The load-time agreement check of the picked path against float32 (auto
  // only, and only when auto picked something other than float32).
  bool checked = false;
  bool passed = false;
  int pose_crops = 0;            // check crops through the pose model
  double pose_agreement = -1;    // top-1 agreement with float32 (0..1); -1 = not measured
  int detector_images = 0;       // check images through the detector
  int detector_boxes = 0;        // float32 boxes on them
  double detector_min_iou = -1;  // smallest IoU of a matched box pair; -1 = not measured
  bool detector_agree = true;    // same count, every IoU >= 0.9
  double check_ms = 0;           // wall time of the check (both precisions, loading excluded)
  std::string fallback;          // why auto fell back to float32; "" = it did not
};

Json PrecisionJson(const PrecisionReport& r);
// PrecisionJson, or null for a report no perceiver filled (a test double's:
// no detector named).
Json PrecisionJsonIfKnown(const PrecisionReport& r);
// The inverse of PrecisionJson (missing keys keep their defaults); a JSON
// value that is not an object gives the defaults.
PrecisionReport PrecisionFromJson(const Json& j);

// The agreement check's thresholds.
constexpr double kPrecisionMinPoseAgreement = 0.99;
constexpr double kPrecisionMinBoxIou = 0.9;

}  // namespace doac

#endif  // DOAC_CORE_PRECISION_H_
