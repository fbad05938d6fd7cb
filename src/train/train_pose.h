// `doac train-pose` and `doac eval-pose` as library calls (torch-free header,
// so the CLI and other tools need not see torch).
//
// Training: a frozen backbone (a DINOv2 .pth checkpoint run natively, or a
// TorchScript backbone) turns a fixed number of augmented views of every
// training image into features once; an MLP head is then trained on those
// features; backbone + best head are written as one TorchScript classifier
// that doac's pose classifier loads directly, with a report of the
// validation metrics next to it.
#ifndef DOAC_TRAIN_TRAIN_POSE_H_
#define DOAC_TRAIN_TRAIN_POSE_H_

#include <cstdint>
#include <string>

namespace doac {

struct TrainPoseOptions {
  std::string data;        // image folder or CSV (dataset.h)
  std::string val;         // separate validation folder/CSV; empty = split `data`
  double val_split = 0.2;  // share of each class held out when `val` is empty; 0 = none
  std::string backbone;    // .pth DINOv2 checkpoint or TorchScript backbone/classifier
  std::string out;         // classifier file to write
  std::string report_dir;  // report.json/.md, confusion.png; empty = folder of `out`
  int epochs = 100;
  uint64_t seed = 0;
  int views = 4;  // cached views per training image (1 plain + augmented)
  int batch = 64;
  double lr = 1e-3;
  double weight_decay = 1e-4;
  double label_smoothing = 0.1;
  double dropout = 0.2;
  int patience = 20;
  bool class_weighted = true;
  std::string device = "cpu";
  int threads = 0;
  bool progress = true;  // progress bars when stderr is a terminal
  bool quiet = false;    // no log lines at all
};

struct TrainPoseSummary {
  int train_images = 0, val_images = 0, num_classes = 0, feature_dim = 0;
  int epochs_run = 0, best_epoch = 0;
  double val_accuracy = -1, val_macro_f1 = -1;
  double cache_seconds = 0, head_seconds_per_epoch = 0;
  std::string report_dir;
};

// Throws doac::Error with one line naming the bad file or flag.
TrainPoseSummary TrainPose(const TrainPoseOptions& opt);

struct EvalPoseOptions {
  std::string model;  // any classifier doac loads (TorchScript or .pth)
  std::string data;   // image folder or CSV
  std::string out;    // report folder; empty = no files
  std::string device = "cpu";
  int threads = 0;
  int batch = 16;
  bool progress = true;
  // Also run the model with Dinov2Options::int8 (a .pth checkpoint only) on
  // the same crops and report how well it agrees with float32.
  bool compare_int8 = false;
  // Instead of `data` (only with compare_int8): a folder of unlabelled images
  // (sorted, not recursive) from which `crops` boxes are cut at random
  // (`seed`), spread evenly over the images.
  std::string images;
  int crops = 500;
  uint64_t seed = 0;
};

// int8 vs float32 on the same crops (EvalPoseOptions::compare_int8). Top-1 is
// the argmax over the model's own classes; the probability difference is the
// largest |p_f32 - p_int8| over the classes of a crop (softmax over all the
// model's outputs), then its max and mean over the crops. Times are medians
// over the batches of (forward ms / crops in the batch), the two models run
// alternately on every batch.
struct Int8Agreement {
  int crops = 0;
  int agree = 0;         // crops with the same top-1 class
  double agreement = 0;  // agree / crops
  double max_prob_diff = 0, mean_prob_diff = 0;
  double f32_ms_per_crop = 0, int8_ms_per_crop = 0;
  int batch = 0;
  double int8_accuracy = -1;  // with labelled data; -1 otherwise
};

struct EvalPoseSummary {
  int images = 0;  // labelled images, or the crops cut from `images`
  double accuracy = 0, macro_f1 = 0, lateral_precision = 0, lateral_recall = 0;
  bool compared_int8 = false;
  Int8Agreement int8;
  std::string markdown;  // the report page
};

// Classifies every image of `data` with the model's own preprocessing and
// class names and writes the same report as training. Labels are matched to
// the model's classes by name; a label the model lacks is an error. With
// compare_int8 the page and report.json ("int8_agreement") gain the
// Int8Agreement; with `images` instead of `data` there are no labels, and
// the report (report.json, report.md; no confusion.png) is the agreement
// alone (accuracy fields stay 0).
EvalPoseSummary EvalPose(const EvalPoseOptions& opt);

}  // namespace doac

#endif  // DOAC_TRAIN_TRAIN_POSE_H_
