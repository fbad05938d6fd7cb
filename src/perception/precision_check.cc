#include "perception/precision_check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/clock.h"
#include "core/error.h"
#include "perception/crop_preprocess.h"
#include "perception/yolo_detector.h"

namespace doac {
namespace {

// One animal: a striped elliptic body, a head toward `heading`, four legs.
// `s` is the body length in pixels.
void DrawAnimal(cv::Mat* img, cv::RNG* rng, cv::Point2f c, float s, bool red) {
  const double heading = rng->uniform(0.0, 2 * CV_PI);
  const double deg = heading * 180 / CV_PI;
  const cv::Scalar body =
      red ? cv::Scalar(30, 30, 220)
          : cv::Scalar(rng->uniform(60, 230), rng->uniform(60, 230), rng->uniform(60, 230));
  const cv::Scalar dark = red ? cv::Scalar(20, 20, 150) : cv::Scalar(25, 25, 25);
  const cv::Size axes(std::max(2, static_cast<int>(s * 0.5f)),
                      std::max(1, static_cast<int>(s * rng->uniform(0.18f, 0.3f))));
  const cv::Point2f dir(static_cast<float>(std::cos(heading)),
                        static_cast<float>(std::sin(heading)));
  const cv::Point2f side(-dir.y, dir.x);
  for (int k = 0; k < 4; ++k) {  // legs
    const float along = (k < 2 ? 0.3f : -0.3f) * s;
    const float across = (k % 2 ? 1.f : -1.f) * axes.height * 0.8f;
    const cv::Point2f a = c + dir * along + side * (across * 0.5f);
    cv::line(*img, a, a + side * across + cv::Point2f(0, s * 0.2f), dark,
             std::max(1, static_cast<int>(s * 0.05f)), cv::LINE_AA);
  }
  cv::ellipse(*img, c, axes, deg, 0, 360, body, cv::FILLED, cv::LINE_AA);
  const int stripes = rng->uniform(0, 7);
  for (int k = 0; k < stripes; ++k) {
    const cv::Point2f m = c + dir * ((k - stripes / 2.f) * s * 0.12f);
    cv::line(*img, m - side * (axes.height * 0.9f), m + side * (axes.height * 0.9f), dark,
             std::max(1, static_cast<int>(s * 0.03f)), cv::LINE_AA);
  }
  const cv::Point2f head = c + dir * (s * 0.55f) + cv::Point2f(0, -s * 0.1f);
  cv::circle(*img, head, std::max(1, static_cast<int>(s * 0.15f)), body, cv::FILLED, cv::LINE_AA);
  cv::circle(*img, head + dir * (s * 0.08f), std::max(1, static_cast<int>(s * 0.03f)), dark,
             cv::FILLED, cv::LINE_AA);
}

// Savanna-like ground: a vertical colour ramp plus fine noise.
cv::Mat Ground(cv::RNG* rng, int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  const cv::Vec3f top(rng->uniform(40.f, 120.f), rng->uniform(90.f, 170.f),
                      rng->uniform(100.f, 200.f));
  const cv::Vec3f bottom(rng->uniform(30.f, 90.f), rng->uniform(80.f, 150.f),
                         rng->uniform(60.f, 160.f));
  for (int y = 0; y < h; ++y) {
    const float t = h > 1 ? static_cast<float>(y) / (h - 1) : 0.f;
    const cv::Vec3f v = top * (1 - t) + bottom * t;
    for (int x = 0; x < w; ++x)
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(v[0]), cv::saturate_cast<uchar>(v[1]),
                    cv::saturate_cast<uchar>(v[2]));
  }
  cv::Mat noise(h, w, CV_8UC3);
  rng->fill(noise, cv::RNG::UNIFORM, 0, 24);
  img += noise;
  return img;
}

std::string Pct(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100 * x);
  return b;
}

}  // namespace

std::vector<cv::Mat> PrecisionCheckCrops(int n, int size) {
  cv::RNG rng(0x70c5e11);  // fixed: the check must give the same result every run
  std::vector<cv::Mat> out;
  for (int i = 0; i < n; ++i) {
    cv::Mat img = Ground(&rng, size, size);
    const cv::Point2f c(size * rng.uniform(0.35f, 0.65f), size * rng.uniform(0.4f, 0.6f));
    DrawAnimal(&img, &rng, c, size * rng.uniform(0.45f, 0.8f), /*red=*/false);
    out.push_back(img);
  }
  return out;
}

std::vector<cv::Mat> PrecisionCheckFrames(int n, int width, int height) {
  cv::RNG rng(0xf4a3e5);
  std::vector<cv::Mat> out;
  for (int i = 0; i < n; ++i) {
    cv::Mat img = Ground(&rng, width, height);
    const int animals = 3 + i % 3;
    for (int k = 0; k < animals; ++k) {
      const cv::Point2f c(width * rng.uniform(0.1f, 0.9f), height * rng.uniform(0.15f, 0.85f));
      DrawAnimal(&img, &rng, c, std::min(width, height) * rng.uniform(0.08f, 0.25f),
                 /*red=*/k == 0);
    }
    out.push_back(img);
  }
  return out;
}

torch::Tensor PoseCheckBatch(const PoseModelInfo& info, int n, int size) {
  const std::vector<cv::Mat> crops = PrecisionCheckCrops(n, size);
  torch::Tensor x = torch::empty({n, 3, size, size});
  float* p = x.data_ptr<float>();
  for (int i = 0; i < n; ++i) {
    const Box whole{0, 0, static_cast<float>(size), static_cast<float>(size)};
    CropToChw(crops[i], whole, size, info.mean, info.std,
              p + static_cast<int64_t>(i) * 3 * size * size);
  }
  return x;
}

double Top1Agreement(const torch::Tensor& a, const torch::Tensor& b) {
  if (a.dim() != 2 || !a.sizes().equals(b.sizes()) || a.size(0) == 0) return 0;
  const torch::Tensor ia = a.to(torch::kCPU, torch::kFloat32).argmax(1);
  const torch::Tensor ib = b.to(torch::kCPU, torch::kFloat32).argmax(1);
  return ia.eq(ib).sum().item<int64_t>() / static_cast<double>(a.size(0));
}

BoxAgreement CompareBoxes(const std::vector<std::vector<RawDetection>>& ref,
                          const std::vector<std::vector<RawDetection>>& cand) {
  BoxAgreement r;
  for (size_t f = 0; f < ref.size() && f < cand.size(); ++f) {
    r.boxes += static_cast<int>(ref[f].size());
    if (ref[f].size() != cand[f].size()) {
      if (r.agree) {
        r.why = "check frame " + std::to_string(f + 1) + ": " + std::to_string(cand[f].size()) +
                " boxes, float32 " + std::to_string(ref[f].size());
      }
      r.agree = false;
      continue;
    }
    std::vector<bool> used(cand[f].size(), false);
    for (const RawDetection& a : ref[f]) {
      int best = -1;
      float best_iou = -1;
      for (size_t k = 0; k < cand[f].size(); ++k) {
        if (used[k]) continue;
        const float iou = IoU(a.box, cand[f][k].box);
        if (iou > best_iou) best_iou = iou, best = static_cast<int>(k);
      }
      if (best >= 0) used[best] = true;
      const double iou = std::max(0.f, best_iou);
      r.min_iou = r.min_iou < 0 ? iou : std::min(r.min_iou, iou);
      if (iou < kPrecisionMinBoxIou && r.agree) {
        char b[96];
        std::snprintf(b, sizeof b, "check frame %zu: a box at IoU %.3f < %.1f", f + 1, iou,
                      kPrecisionMinBoxIou);
        r.why = b;
        r.agree = false;
      }
    }
  }
  if (ref.size() != cand.size()) r.agree = false, r.why = "different number of check frames";
  return r;
}

std::unique_ptr<PoseBackend> SelectPoseBackend(Precision pick, const PoseLoader& load,
                                               const std::string& what, PrecisionReport* report) {
  if (pick == Precision::kFp32 || pick == Precision::kAuto) {
    report->pose = "fp32";
    return load(Precision::kFp32);
  }
  std::unique_ptr<PoseBackend> cand = load(pick);
  std::unique_ptr<PoseBackend> ref = load(Precision::kFp32);
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  const torch::Tensor x =
      PoseCheckBatch(ref->info(), kPrecisionCheckCrops, kPrecisionCheckCropSize);
  const torch::Tensor a = ref->Logits(x);
  const torch::Tensor b = cand->Logits(x);
  const double agreement = Top1Agreement(a, b);
  report->checked = true;
  report->pose_crops = kPrecisionCheckCrops;
  report->pose_agreement = agreement;
  report->check_ms += MsSince(t0);
  const bool ok = agreement >= kPrecisionMinPoseAgreement;
  report->passed = ok && report->detector_agree;
  if (ok) {
    report->pose = PrecisionName(pick);
    return cand;
  }
  const int same = static_cast<int>(std::lround(agreement * kPrecisionCheckCrops));
  const std::string why = "pose " + std::string(PrecisionName(pick)) +
                          " top-1 agrees with float32 on " + std::to_string(same) + " of " +
                          std::to_string(kPrecisionCheckCrops) + " check crops (" + Pct(agreement) +
                          " < " + Pct(kPrecisionMinPoseAgreement) + ")";
  report->fallback += (report->fallback.empty() ? "" : "; ") + why;
  std::fprintf(stderr, "doac: --precision auto: %s: %s: running the pose model in float32\n",
               what.c_str(), why.c_str());
  report->pose = "fp32";
  return ref;
}

std::unique_ptr<YoloDetector> SelectDetector(Precision pick, const DetectorLoader& load,
                                             const std::string& what, PrecisionReport* report) {
  if (pick != Precision::kBf16) {  // the detector has no int8 path
    report->detector = "fp32";
    return load(Precision::kFp32);
  }
  std::unique_ptr<YoloDetector> cand = load(pick);
  std::unique_ptr<YoloDetector> ref = load(Precision::kFp32);
  const auto t0 = std::chrono::steady_clock::now();
  // Frames of the detector's input size, 16:9 like a drone video.
  const int w = ref->imgsz(), h = std::max(32, ref->imgsz() * 9 / 16);
  std::vector<std::vector<RawDetection>> ra, rb;
  for (const cv::Mat& f : PrecisionCheckFrames(kPrecisionCheckFrames, w, h)) {
    ra.push_back(ref->Detect(f));
    rb.push_back(cand->Detect(f));
  }
  const BoxAgreement ag = CompareBoxes(ra, rb);
  report->checked = true;
  report->detector_images = kPrecisionCheckFrames;
  report->detector_boxes = ag.boxes;
  report->detector_min_iou = ag.min_iou;
  report->detector_agree = ag.agree;
  report->check_ms += MsSince(t0);
  report->passed = ag.agree && (report->pose_agreement < 0 ||
                                report->pose_agreement >= kPrecisionMinPoseAgreement);
  if (ag.agree) {
    report->detector = PrecisionName(pick);
    return cand;
  }
  const std::string why = "detector " + std::string(PrecisionName(pick)) + ": " + ag.why;
  report->fallback += (report->fallback.empty() ? "" : "; ") + why;
  std::fprintf(stderr, "doac: --precision auto: %s: %s: running the detector in float32\n",
               what.c_str(), why.c_str());
  report->detector = "fp32";
  return ref;
}

}  // namespace doac
