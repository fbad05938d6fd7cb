// `doac eval-pose`: the training report (accuracy, macro-F1, per-class
// recall, confusion matrix, lateral precision/recall) for any pose classifier;
// with --compare-int8, how well its dynamic-int8 twin agrees with float32
// (also on random crops of unlabelled images, --images).
#include <cstdio>
#include <memory>

#include "apps/doac/command.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "train/train_pose.h"

namespace doac::app {
namespace cmd_eval_pose {

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "eval-pose",
      "Evaluate a pose classifier on labelled crops (folder or CSV); --compare-int8: int8 vs "
      "float32");
  auto o = std::make_shared<EvalPoseOptions>();
  auto no_progress = std::make_shared<bool>(false);
  sub->add_option("--model", o->model, "Pose classifier (TorchScript or DINOv2 .pth)")->required();
  sub->add_option("--data", o->data,
                  "Labelled crops: class sub-folders or CSV of path,label (or --images)");
  sub->add_flag("--compare-int8", o->compare_int8,
                "Also run the model in dynamic int8 (.pth only) and report its top-1 agreement "
                "with float32");
  sub->add_option("--images", o->images,
                  "With --compare-int8, instead of --data: folder of unlabelled images to cut "
                  "random crops from");
  sub->add_option("--crops", o->crops, "Random crops cut from --images")
      ->capture_default_str()
      ->check(Within(1, 1000000));
  sub->add_option("--seed", o->seed, "Seed of the random crops")->capture_default_str();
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

}  // namespace cmd_eval_pose

DOAC_COMMAND(eval_pose, cmd_eval_pose::Setup);

}  // namespace doac::app
