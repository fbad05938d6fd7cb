// `doac train-pose`: train the pose head on a frozen DINOv2 (or TorchScript)
// backbone and write a classifier doac loads directly (docs/training.md).
#include <cstdio>
#include <memory>

#include "apps/doac/command.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "train/train_pose.h"

namespace doac::app {
namespace cmd_train_pose {

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "train-pose", "Train the pose classifier head on labelled crops (image folder or CSV)");
  auto o = std::make_shared<TrainPoseOptions>();
  auto no_progress = std::make_shared<bool>(false);
  auto unweighted = std::make_shared<bool>(false);
  sub->add_option("--data", o->data,
                  "Training crops: folder with one sub-folder per class, or CSV "
                  "of path,label")
      ->required();
  sub->add_option("--backbone", o->backbone,
                  "Frozen backbone: DINOv2 torch.save checkpoint (.pth) or TorchScript file")
      ->required();
  sub->add_option("--out", o->out, "Classifier file to write (TorchScript, e.g. pose.pt)")
      ->required();
  auto* val = sub->add_option("--val", o->val, "Separate validation folder or CSV");
  sub->add_option("--val-split", o->val_split,
                  "Share of each class held out for validation when --val is absent (default 0.2;"
                  " 0 = none)")
      ->excludes(val);
  sub->add_option("--report-dir", o->report_dir,
                  "Where report.json, report.md and confusion.png go (default: folder of --out)");
  sub->add_option("--epochs", o->epochs, "Maximum head epochs")->capture_default_str();
  sub->add_option("--seed", o->seed, "Seed for the split, augmentation, init and sampling")
      ->capture_default_str()
      ->check(Within(0, 1.8e19));
  sub->add_option("--views", o->views, "Cached views per training image (1 plain + augmented ones)")
      ->capture_default_str();
  sub->add_option("--batch", o->batch, "Head batch size")->capture_default_str();
  sub->add_option("--lr", o->lr, "Peak learning rate (cosine decay)")->capture_default_str();
  sub->add_option("--weight-decay", o->weight_decay, "AdamW weight decay")->capture_default_str();
  sub->add_option("--label-smoothing", o->label_smoothing, "Label smoothing")
      ->capture_default_str();
  sub->add_option("--dropout", o->dropout, "Dropout in the head")->capture_default_str();
  sub->add_option("--patience", o->patience,
                  "Stop after this many epochs without a better validation accuracy")
      ->capture_default_str();
  sub->add_flag("--no-class-weights", *unweighted,
                "Sample crops uniformly instead of balancing classes");
  sub->add_option("--device", o->device, "cpu or cuda[:N]")->capture_default_str();
  sub->add_option("--threads", o->threads, "Intra-op threads (0 = library default)")
      ->capture_default_str()
      ->check(Within(0, 1024));
  sub->add_flag("--no-progress", *no_progress, "No progress bars");
  sub->add_flag("-q,--quiet", o->quiet, "No log lines");
  sub->callback([=] {
    TrainPoseOptions opt = *o;
    opt.progress = !*no_progress;
    opt.class_weighted = !*unweighted;
    const TrainPoseSummary s = TrainPose(opt);
    std::printf(
        "%s: validation accuracy %.1f %%, macro-F1 %.1f %% (best epoch %d of %d); "
        "report in %s\n",
        opt.out.c_str(), 100 * s.val_accuracy, 100 * s.val_macro_f1, s.best_epoch, s.epochs_run,
        s.report_dir.c_str());
  });
}

}  // namespace cmd_train_pose

DOAC_COMMAND(train_pose, cmd_train_pose::Setup);

}  // namespace doac::app
