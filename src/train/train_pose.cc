#include "train/train_pose.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "perception/runtime.h"
#include "train/dataset.h"
#include "train/feature_cache.h"
#include "train/head.h"
#include "train/progress.h"
#include "train/report.h"

namespace doac {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The numeric flags' ranges (docs/training.md): beyond them training runs
// but learns nothing (--lr 1e30 ends at chance) or never ends.
void CheckOptions(const TrainPoseOptions& o) {
  if (o.data.empty()) throw Error("--data: required (image folder or CSV)");
  if (o.backbone.empty()) throw Error("--backbone: required (.pth DINOv2 or TorchScript)");
  if (o.out.empty()) throw Error("--out: required (classifier file to write)");
  // lo_open: lo itself is outside; hi_open: hi itself is outside.
  auto in = [](const char* flag, double v, double lo, double hi, bool lo_open, bool hi_open) {
    const bool ok =
        std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (ok) return;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s %g: must be in %c%g, %g%c", flag, v, lo_open ? '(' : '[', lo,
                  hi, hi_open ? ')' : ']');
    throw Error(buf);
  };
  in("--epochs", o.epochs, 1, 100000, false, false);
  in("--views", o.views, 1, 100, false, false);
  in("--batch", o.batch, 1, 65536, false, false);
  in("--val-split", o.val_split, 0, 1, false, true);
  in("--lr", o.lr, 0, 1, true, false);
  in("--weight-decay", o.weight_decay, 0, 1, false, false);
  in("--label-smoothing", o.label_smoothing, 0, 1, false, true);
  in("--dropout", o.dropout, 0, 1, false, true);
  in("--patience", o.patience, 1, 100000, false, false);
}

std::string ReportDir(const std::string& report_dir, const std::string& out) {
  if (!report_dir.empty()) return report_dir;
  const auto parent = std::filesystem::path(out).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

TrainPoseSummary TrainPose(const TrainPoseOptions& opt) {
  CheckOptions(opt);
  auto log = [&](const std::string& s) {
    if (!opt.quiet) std::fprintf(stderr, "train-pose: %s\n", s.c_str());
  };
  const bool bars = opt.progress && !opt.quiet;

  PoseDataset train, val;
  if (!opt.val.empty()) {
    train = LoadPoseDataset(opt.data);
    val = LoadPoseDataset(opt.val);
  } else {
    SplitDataset(LoadPoseDataset(opt.data), opt.val_split, opt.seed, &train, &val);
  }
  if (train.images.empty()) throw Error(opt.data + ": no training images");
  const ClassSet classes = ClassSetFor(train);
  const std::vector<int> train_labels = LabelIndices(train, classes);
  const std::vector<int> val_labels = LabelIndices(val, classes);
  log(std::to_string(train.images.size()) + " training and " + std::to_string(val.images.size()) +
      " validation images, " + std::to_string(classes.size()) + " classes");

  RuntimeOptions rt;
  rt.device = opt.device;
  rt.threads = opt.threads;
  rt.freeze = false;
  rt.warmup = 0;
  ApplyThreads(opt.threads);
  std::unique_ptr<FeatureExtractor> backbone = LoadBackbone(opt.backbone, rt);
  log(backbone->Describe());

  TrainPoseSummary sum;
  sum.train_images = static_cast<int>(train.images.size());
  sum.val_images = static_cast<int>(val.images.size());
  sum.num_classes = classes.size();
  sum.feature_dim = backbone->dim();

  // Features, once: `views` views per training image, the plain view of
  // each validation image.
  const auto t_cache = Clock::now();
  FeatureCacheOptions cache_opt;
  cache_opt.views = opt.views;
  cache_opt.seed = opt.seed;
  FeatureSet train_fs, val_fs;
  {
    ProgressBar bar("features (train)", train.images.size(), bars);
    train_fs = BuildFeatureSet(train, train_labels, classes, *backbone, cache_opt,
                               [&](size_t d, size_t) { bar.Update(d); });
  }
  if (!val.images.empty()) {
    FeatureCacheOptions v = cache_opt;
    v.views = 1;
    ProgressBar bar("features (val)  ", val.images.size(), bars);
    val_fs = BuildFeatureSet(val, val_labels, classes, *backbone, v,
                             [&](size_t d, size_t) { bar.Update(d); });
  }
  sum.cache_seconds = Since(t_cache);
  log("cached " + std::to_string(train_fs.size() + val_fs.size()) + " feature vectors in " +
      std::to_string(sum.cache_seconds) + " s");

  HeadTrainOptions ho;
  ho.epochs = opt.epochs;
  ho.batch = opt.batch;
  ho.lr = opt.lr;
  ho.weight_decay = opt.weight_decay;
  ho.label_smoothing = opt.label_smoothing;
  ho.dropout = opt.dropout;
  ho.patience = opt.patience;
  ho.class_weighted = opt.class_weighted;
  ho.seed = opt.seed;
  HeadTrainResult res;
  {
    ProgressBar bar("head", opt.epochs, bars);
    res = TrainHead(train_fs, val.images.empty() ? nullptr : &val_fs, classes.size(), ho,
                    [&](const EpochStats& s) {
                      char buf[96];
                      std::snprintf(buf, sizeof buf, "loss %.3f train %.1f%% val %.1f%%", s.loss,
                                    100 * s.train_acc, 100 * s.val_acc);
                      bar.Update(s.epoch, buf);
                    });
  }
  sum.epochs_run = static_cast<int>(res.history.size());
  sum.best_epoch = res.best_epoch;
  double head_s = 0;
  for (const auto& e : res.history) head_s += e.seconds;
  sum.head_seconds_per_epoch = head_s / std::max(1, sum.epochs_run);

  // The classifier file: backbone + best head, the names in training order.
  PoseModelInfo names;
  names.class_names = classes.names;
  names.extra_classes = classes.extra;
  backbone->ExportClassifier(res.head->Tensors(), names, opt.out);
  log("wrote " + opt.out);

  // Report on the validation images (training images when there are none).
  const bool on_val = !val.images.empty();
  torch::Tensor x = on_val ? val_fs.x : train_fs.x;
  std::vector<int> truth;
  std::vector<int64_t> rows;
  const FeatureSet& fs = on_val ? val_fs : train_fs;
  for (int64_t i = 0; i < fs.size(); ++i) {
    // Plain views only: every row of val, views 0 of train.
    if (on_val || i == 0 || fs.image[i] != fs.image[i - 1]) {
      rows.push_back(i);
      truth.push_back(static_cast<int>(fs.y[i]));
    }
  }
  const std::vector<int> pred = Predict(res.head, x.index_select(0, torch::tensor(rows)));
  const PoseReport report = ComputeReport(classes, truth, pred);
  sum.val_accuracy = report.accuracy;
  sum.val_macro_f1 = report.macro_f1;
  sum.report_dir = ReportDir(opt.report_dir, opt.out);

  nlohmann::json history = nlohmann::json::array();
  for (const auto& e : res.history) {
    history.push_back({{"epoch", e.epoch},
                       {"loss", e.loss},
                       {"train_acc", e.train_acc},
                       {"val_acc", e.val_acc},
                       {"lr", e.lr},
                       {"seconds", e.seconds}});
  }
  nlohmann::json extra;
  extra["model"] = opt.out;
  extra["evaluated_on"] = on_val ? "validation" : "training images (no validation set)";
  extra["training"] = {
      {"data", opt.data},
      {"val", opt.val.empty() ? nlohmann::json(opt.val_split) : nlohmann::json(opt.val)},
      {"backbone", backbone->Describe()},
      {"train_images", sum.train_images},
      {"val_images", sum.val_images},
      {"views", opt.views},
      {"seed", opt.seed},
      {"epochs", opt.epochs},
      {"epochs_run", sum.epochs_run},
      {"best_epoch", sum.best_epoch},
      {"stopped_early", res.stopped_early},
      {"lr", opt.lr},
      {"weight_decay", opt.weight_decay},
      {"label_smoothing", opt.label_smoothing},
      {"dropout", opt.dropout},
      {"class_weighted", opt.class_weighted},
      {"feature_cache_seconds", sum.cache_seconds},
      {"head_seconds_per_epoch", sum.head_seconds_per_epoch},
      {"history", history}};
  std::vector<std::string> context = {
      "model: " + opt.out, "backbone: " + backbone->Describe(),
      "training data: " + opt.data + " (" + std::to_string(sum.train_images) + " images, " +
          std::to_string(opt.views) + " views each)",
      std::string("evaluated on: ") +
          (on_val ? (opt.val.empty() ? "held-out split of the training data" : opt.val) + " (" +
                        std::to_string(sum.val_images) + " images)"
                  : "training images (no validation set: optimistic)"),
      "best epoch " + std::to_string(sum.best_epoch) + " of " + std::to_string(sum.epochs_run) +
          " run (seed " + std::to_string(opt.seed) + ")"};
  WriteReportFiles(sum.report_dir, report, extra, "Pose classifier training report", context);
  char buf[160];
  std::snprintf(buf, sizeof buf, "accuracy %.1f %%, macro-F1 %.1f %%, lateral P/R %.1f/%.1f %%",
                100 * report.accuracy, 100 * report.macro_f1, 100 * report.lateral_precision,
                100 * report.lateral_recall);
  log(std::string(buf) + "; report in " + sum.report_dir);
  return sum;
}

}  // namespace doac
