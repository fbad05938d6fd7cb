// `doac eval-pose`: any classifier doac loads, on a labelled folder or CSV;
// optionally int8 vs float32 agreement, also on random crops of unlabelled
// images.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <opencv2/core.hpp>
#include <random>

#include "core/atomic_file.h"
#include "core/error.h"
#include "perception/pose_backend.h"
#include "perception/runtime.h"
#include "train/dataset.h"
#include "train/feature_cache.h"
#include "train/progress.h"
#include "train/report.h"
#include "train/train_pose.h"

namespace doac {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string Fmt(const char* f, double a, double b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
}

// A random box inside a w x h image: side 3 % to 30 % of the shorter image
// side (at least 16 px, or the whole side when smaller), aspect 1:2 to 2:1,
// anywhere in the frame. The sizes of animals in drone frames, roughly.
cv::Rect RandomRect(int w, int h, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int short_side = std::min(w, h);
  const double side =
      std::max<double>(std::min(16, short_side), (0.03 + 0.27 * u01(*rng)) * short_side);
  const double aspect = std::exp(std::log(0.5) + std::log(4.0) * u01(*rng));
  const int bw = std::clamp(static_cast<int>(std::lround(side * std::sqrt(aspect))), 1, w);
  const int bh = std::clamp(static_cast<int>(std::lround(side / std::sqrt(aspect))), 1, h);
  const int x = static_cast<int>(u01(*rng) * (w - bw + 1));
  const int y = static_cast<int>(u01(*rng) * (h - bh + 1));
  return cv::Rect(std::min(x, w - bw), std::min(y, h - bh), bw, bh);
}

// Runs float32 (and, when `int8` is set, int8) on batches of crops; keeps
// the float32 top-1 per crop and the agreement statistics.
class BatchRunner {
 public:
  BatchRunner(PoseBackend* f32, PoseBackend* int8, torch::Device device, int batch)
      : f32_(f32), int8_(int8), device_(device), batch_(batch) {}

  void Add(torch::Tensor chw) {
    pending_.push_back(std::move(chw));
    if (static_cast<int>(pending_.size()) >= batch_) Flush();
  }

  void Flush() {
    if (pending_.empty()) return;
    torch::NoGradGuard no_grad;
    const torch::Tensor x = torch::stack(pending_).to(device_);
    const double n = static_cast<double>(pending_.size());
    pending_.clear();
    double f32_ms = 0, int8_ms = 0;
    torch::Tensor lf, lq;
    // Alternate which model runs first, so neither always meets warm caches.
    if (int8_ && (batches_ % 2) == 1) lq = Run(int8_, x, &int8_ms);
    lf = Run(f32_, x, &f32_ms);
    if (int8_ && !lq.defined()) lq = Run(int8_, x, &int8_ms);
    ++batches_;
    const torch::Tensor top = lf.argmax(1).to(torch::kLong).contiguous();
    pred_.insert(pred_.end(), top.data_ptr<int64_t>(), top.data_ptr<int64_t>() + top.numel());
    if (!int8_) return;
    const torch::Tensor top_q = lq.argmax(1).to(torch::kLong).contiguous();
    pred_int8_.insert(pred_int8_.end(), top_q.data_ptr<int64_t>(),
                      top_q.data_ptr<int64_t>() + top_q.numel());
    const torch::Tensor diff = (torch::softmax(lf, 1) - torch::softmax(lq, 1)).abs().amax(1);
    a_.crops += static_cast<int>(n);
    a_.agree += static_cast<int>(top.eq(top_q).sum().item<int64_t>());
    a_.max_prob_diff = std::max(a_.max_prob_diff, diff.max().item<double>());
    diff_sum_ += diff.sum().item<double>();
    f32_per_crop_.push_back(f32_ms / n);
    int8_per_crop_.push_back(int8_ms / n);
  }

  const std::vector<int>& pred() const { return pred_; }
  const std::vector<int>& pred_int8() const { return pred_int8_; }

  Int8Agreement Agreement() const {
    Int8Agreement a = a_;
    a.batch = batch_;
    if (a.crops > 0) {
      a.agreement = static_cast<double>(a.agree) / a.crops;
      a.mean_prob_diff = diff_sum_ / a.crops;
    }
    a.f32_ms_per_crop = Median(f32_per_crop_);
    a.int8_ms_per_crop = Median(int8_per_crop_);
    return a;
  }

 private:
  static torch::Tensor Run(PoseBackend* m, const torch::Tensor& x, double* ms) {
    const auto t0 = std::chrono::steady_clock::now();
    torch::Tensor l = m->Logits(x).to(torch::kCPU, torch::kFloat32);
    *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return l;
  }

  PoseBackend* f32_;
  PoseBackend* int8_;
  torch::Device device_;
  int batch_;
  std::vector<torch::Tensor> pending_;
  std::vector<int> pred_, pred_int8_;
  Int8Agreement a_;
  double diff_sum_ = 0;
  int batches_ = 0;
  std::vector<double> f32_per_crop_, int8_per_crop_;
};

std::string AgreementMarkdown(const Int8Agreement& a) {
  std::string md = "## int8 vs float32\n\n| metric | value |\n|---|---|\n";
  md += "| crops | " + std::to_string(a.crops) + " |\n";
  md += "| top-1 agreement | " + Fmt("%.1f %%", 100 * a.agreement) + " (" +
        std::to_string(a.agree) + " of " + std::to_string(a.crops) + ") |\n";
  md += "| max / mean \\|prob diff\\| | " + Fmt("%.4f / %.4f", a.max_prob_diff, a.mean_prob_diff) +
        " |\n";
  md += "| ms per crop, float32 / int8 (batch " + std::to_string(a.batch) + ", medians) | " +
        Fmt("%.1f / %.1f", a.f32_ms_per_crop, a.int8_ms_per_crop) + " |\n";
  if (a.int8_accuracy >= 0)
    md += "| int8 accuracy | " + Fmt("%.1f %%", 100 * a.int8_accuracy) + " |\n";
  return md + "\n";
}

nlohmann::json AgreementJson(const Int8Agreement& a) {
  nlohmann::json j = {{"crops", a.crops},
                      {"agree", a.agree},
                      {"agreement", a.agreement},
                      {"max_prob_diff", a.max_prob_diff},
                      {"mean_prob_diff", a.mean_prob_diff},
                      {"f32_ms_per_crop", a.f32_ms_per_crop},
                      {"int8_ms_per_crop", a.int8_ms_per_crop},
                      {"batch", a.batch}};
  if (a.int8_accuracy >= 0) j["int8_accuracy"] = a.int8_accuracy;
  return j;
}

}  // namespace

EvalPoseSummary EvalPose(const EvalPoseOptions& opt) {
  if (opt.model.empty()) throw Error("--model: required (pose classifier file)");
  if (!opt.data.empty() && !opt.images.empty()) {
    throw Error("--images: not with --data (labelled crops or random crops, not both)");
  }
  if (!opt.images.empty() && !opt.compare_int8) {
    throw Error("--images: only with --compare-int8 (unlabelled crops have no accuracy)");
  }
  if (opt.data.empty() && opt.images.empty()) {
    throw Error("--data: required (image folder or CSV), or --images with --compare-int8");
  }
  if (opt.batch < 1) throw Error("--batch: must be at least 1");
  if (opt.crops < 1) throw Error("--crops: must be at least 1");
  if (opt.compare_int8 && IsTorchScriptFile(opt.model)) {
    throw Error(opt.model +
                ": --compare-int8 needs the native DINOv2 .pth checkpoint, not a TorchScript file");
  }
  RuntimeOptions rt;
  rt.device = opt.device;
  rt.threads = opt.threads;
  ApplyThreads(opt.threads);
  const bool labelled = !opt.data.empty();
  PoseDataset data;
  if (labelled) data = LoadPoseDataset(opt.data);
  const std::vector<std::string> image_files =
      labelled ? std::vector<std::string>{} : ListImages(opt.images);
  std::unique_ptr<PoseBackend> model = LoadPoseBackend(opt.model, rt);
  std::unique_ptr<PoseBackend> model_int8;
  if (opt.compare_int8) {
    RuntimeOptions rt8 = rt;
    rt8.pose_int8 = true;
    model_int8 = LoadPoseBackend(opt.model, rt8);
  }
  const PoseModelInfo& info = model->info();
  const ClassSet classes = ClassSetFromNames(info.class_names);
  std::vector<int> truth;
  if (labelled) truth = LabelIndices(data, classes);
  BatchRunner runner(model.get(), model_int8.get(), ParseDevice(opt.device), opt.batch);

  if (labelled) {
    ProgressBar bar("eval-pose", data.images.size(), opt.progress);
    for (size_t i = 0; i < data.images.size(); ++i) {
      runner.Add(PreprocessImage(ReadImage(data.images[i].path), info));
      bar.Update(i + 1);
    }
    runner.Flush();
  } else {
    // Crops spread evenly over the images (the first ones get the remainder);
    // each image is decoded once.
    std::mt19937_64 rng(opt.seed);
    ProgressBar bar("eval-pose", opt.crops, opt.progress);
    const int n_img = static_cast<int>(image_files.size());
    int done = 0;
    for (int i = 0; i < n_img; ++i) {
      const int share = opt.crops / n_img + (i < opt.crops % n_img ? 1 : 0);
      if (share == 0) continue;
      const cv::Mat bgr = ReadImage(image_files[i]);
      for (int k = 0; k < share; ++k) {
        runner.Add(PreprocessImage(bgr(RandomRect(bgr.cols, bgr.rows, &rng)), info));
        bar.Update(++done);
      }
    }
    runner.Flush();
  }

  EvalPoseSummary sum;
  sum.compared_int8 = opt.compare_int8;
  if (opt.compare_int8) {
    sum.int8 = runner.Agreement();
    if (labelled) {
      int right = 0;
      for (size_t i = 0; i < truth.size(); ++i) right += runner.pred_int8()[i] == truth[i];
      sum.int8.int8_accuracy = truth.empty() ? 0 : static_cast<double>(right) / truth.size();
    }
  }
  const nlohmann::json agreement =
      opt.compare_int8 ? AgreementJson(sum.int8) : nlohmann::json(nullptr);
  if (!labelled) {
    sum.images = sum.int8.crops;
    const std::vector<std::string> context = {
        "model: " + opt.model, "images: " + opt.images + " (" + std::to_string(image_files.size()) +
                                   " files), " + std::to_string(opt.crops) +
                                   " random crops, seed " + std::to_string(opt.seed)};
    sum.markdown = "# Pose classifier int8 vs float32\n\n";
    for (const auto& c : context) sum.markdown += "- " + c + "\n";
    sum.markdown += "\n" + AgreementMarkdown(sum.int8);
    if (!opt.out.empty()) {
      MakeDirs(opt.out);
      const nlohmann::json j = {{"model", opt.model},
                                {"images", opt.images},
                                {"crops", opt.crops},
                                {"seed", opt.seed},
                                {"int8_agreement", agreement}};
      WriteFileAtomic(opt.out + "/report.json", j.dump(2) + "\n");
      WriteFileAtomic(opt.out + "/report.md", sum.markdown);
    }
    return sum;
  }

  const PoseReport report = ComputeReport(classes, truth, runner.pred());
  const std::vector<std::string> context = {
      "model: " + opt.model,
      "data: " + opt.data + " (" + std::to_string(data.images.size()) + " images)"};
  sum.images = static_cast<int>(data.images.size());
  sum.accuracy = report.accuracy;
  sum.macro_f1 = report.macro_f1;
  sum.lateral_precision = report.lateral_precision;
  sum.lateral_recall = report.lateral_recall;
  sum.markdown = ReportToMarkdown(report, "Pose classifier evaluation", context);
  if (opt.compare_int8) sum.markdown += "\n" + AgreementMarkdown(sum.int8);
  if (!opt.out.empty()) {
    nlohmann::json extra = {{"model", opt.model}, {"data", opt.data}, {"evaluated_on", opt.data}};
    if (opt.compare_int8) extra["int8_agreement"] = agreement;
    WriteReportFiles(opt.out, report, extra, "Pose classifier evaluation", context);
    if (opt.compare_int8) WriteFileAtomic(opt.out + "/report.md", sum.markdown);
  }
  return sum;
}

}  // namespace doac
