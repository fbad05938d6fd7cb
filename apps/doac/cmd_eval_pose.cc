// `doac eval-pose`: the training report (accuracy, macro-F1, per-class
// recall, confusion matrix, lateral precision/recall) for any pose classifier.
#include <cstdio>
#include <memory>

#include "apps/doac/command.h"
#include "apps/doac/flag_checks.h"
#include "core/error.h"
#include "train/train_pose.h"

namespace doac::app {
namespace {

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand("eval-pose",
                                 "Evaluate a pose classifier on labelled crops (folder or CSV)");
  auto o = std::make_shared<EvalPoseOptions>();
  auto no_progress = std::make_shared<bool>(false);
  sub->add_option("--model", o->model, "Pose classifier (TorchScript or DINOv2 .pth)")->required();
  sub->add_option("--data", o->data, "Labelled crops: class sub-folders or CSV of path,label")
      ->required();
  sub->add_option("--out", o->out,
                  "Folder for report.json, report.md and confusion.png (default: print only)");
  sub->add_option("--device", o->device, "cpu or cuda[:N]")->capture_default_str();
  sub->add_option("--threads", o->threads, "Intra-op threads (0 = library default)")
      ->capture_default_str()
      ->check(Within(0, 1024));
  sub->add_option("--batch", o->batch, "Crops per forward")
      ->capture_default_str()
      ->check(Within(1, 4096));
  sub->add_flag("--no-progress", *no_progress, "No progress bar");
  sub->callback([=] {
    EvalPoseOptions opt = *o;
    opt.progress = !*no_progress;
    const EvalPoseSummary s = EvalPose(opt);
    std::printf("%s", s.markdown.c_str());
  });
}

}  // namespace

DOAC_COMMAND(eval_pose, Setup);

}  // namespace doac::app
