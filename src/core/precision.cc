#include "core/precision.h"

#include <cmath>

#include "core/error.h"

namespace doac {

const char* PrecisionName(Precision p) {
  switch (p) {
    case Precision::kAuto:
      return "auto";
    case Precision::kFp32:
      return "fp32";
    case Precision::kBf16:
      return "bf16";
    case Precision::kInt8:
      return "int8";
  }
  return "fp32";
}

Precision ParsePrecision(const std::string& name) {
  for (Precision p : {Precision::kAuto, Precision::kFp32, Precision::kBf16, Precision::kInt8})
    if (name == PrecisionName(p)) return p;
  throw Error("--precision " + name + ": expected auto, fp32, bf16 or int8");
}

namespace {
double Round4(double x) { return std::round(x * 10000) / 10000; }
}  // namespace

Json PrecisionJson(const PrecisionReport& r) {
  Json j = {{"requested", r.requested},
            {"pose", r.pose.empty() ? Json() : Json(r.pose)},
            {"detector", r.detector.empty() ? Json() : Json(r.detector)},
            {"cpu", r.cpu},
            {"checked", r.checked}};
  if (r.requested == "auto") {
    j["auto_pose"] = r.auto_pose;
    j["auto_detector"] = r.auto_detector;
  }
  if (r.checked) {
    j["passed"] = r.passed;
    j["pose_crops"] = r.pose_crops;
    j["pose_agreement"] = r.pose_agreement < 0 ? Json() : Json(Round4(r.pose_agreement));
    j["detector_images"] = r.detector_images;
    j["detector_boxes"] = r.detector_boxes;
    j["detector_agree"] = r.detector_agree;
    j["detector_min_iou"] = r.detector_min_iou < 0 ? Json() : Json(Round4(r.detector_min_iou));
    j["check_ms"] = std::round(r.check_ms);
  }
  if (!r.fallback.empty()) j["fallback"] = r.fallback;
  return j;
}

Json PrecisionJsonIfKnown(const PrecisionReport& r) {
  return r.detector.empty() ? Json() : PrecisionJson(r);
}

PrecisionReport PrecisionFromJson(const Json& j) {
  PrecisionReport r;
  if (!j.is_object()) return r;
  auto str = [&](const char* k, std::string* v) {
    if (j.contains(k) && j[k].is_string()) *v = j[k].get<std::string>();
  };
  auto num = [&](const char* k, double* v) {
    if (j.contains(k) && j[k].is_number()) *v = j[k].get<double>();
  };
  auto boolean = [&](const char* k, bool* v) {
    if (j.contains(k) && j[k].is_boolean()) *v = j[k].get<bool>();
  };
  str("requested", &r.requested);
  str("pose", &r.pose);
  str("detector", &r.detector);
  str("cpu", &r.cpu);
  str("auto_pose", &r.auto_pose);
  str("auto_detector", &r.auto_detector);
  str("fallback", &r.fallback);
  boolean("checked", &r.checked);
  boolean("passed", &r.passed);
  boolean("detector_agree", &r.detector_agree);
  num("pose_agreement", &r.pose_agreement);
  num("detector_min_iou", &r.detector_min_iou);
  num("check_ms", &r.check_ms);
  double n = 0;
  if (j.contains("pose_crops")) num("pose_crops", &n), r.pose_crops = static_cast<int>(n);
  n = 0;
  if (j.contains("detector_images"))
    num("detector_images", &n), r.detector_images = static_cast<int>(n);
  n = 0;
  if (j.contains("detector_boxes"))
    num("detector_boxes", &n), r.detector_boxes = static_cast<int>(n);
  return r;
}

}  // namespace doac
