// Command-line flags for perception, shared by every doac subcommand that
// runs the models (trace, bench, detect, live flight, ...). Header-only and
// torch-free: include it from apps/doac/cmd_*.cc.
//
//   AddPerceptionFlags(sub, &opts, /*require_detector=*/true);
#ifndef DOAC_PERCEPTION_CLI_OPTIONS_H_
#define DOAC_PERCEPTION_CLI_OPTIONS_H_


#include <CLI/CLI.hpp>
#include <cstdlib>
#include <string>

#include "core/flag_checks.h"
#include "perception/perceiver.h"

namespace doac {

inline void AddPerceptionFlags(CLI::App* sub, PerceptionOptions* o, bool require_detector) {
  auto* det = sub->add_option("--detector", o->detector_path,
                              "YOLO11 detector: ultralytics TorchScript export (.torchscript)");
  if (require_detector) det->required();
  sub->add_option("--pose", o->pose_path,
                  "pose classifier: TorchScript with doac.json, or a DINOv2 .pth checkpoint");
  sub->add_option("--device", o->device, "cpu, cuda or cuda:N")->capture_default_str();
  sub->add_option("--threads", o->threads, "intra-op threads (0 = library default)")
      ->capture_default_str()
      ->check(Within(0, 1024));
  sub->add_option("--conf", o->conf_threshold, "detector confidence threshold")
      ->capture_default_str()
      ->check(Within(0, 1));
  sub->add_option("--iou", o->iou_threshold, "NMS IoU threshold")
      ->capture_default_str()
      ->check(Within(0, 1));
  sub->add_option("--max-det", o->max_det, "at most this many boxes per frame")
      ->capture_default_str()
      ->check(Within(1, 100000));
  sub->add_option("--classes", o->classes,
                  "keep only these detector classes (names or ids, comma separated)")
      ->delimiter(',');
  sub->add_flag("--tiled", o->tiled, "tiled inference for small animals in big frames");
  sub->add_option("--tile-overlap", o->tile_overlap, "overlap of neighbouring tiles (0..0.9)")
      ->capture_default_str()
      ->check(Within(0, 0.9));
  sub->add_option("--max-pose-crops", o->max_pose_crops,
                  "classify the pose of at most this many largest boxes per frame")
      ->capture_default_str()
      ->check(Within(0, 10000));
  sub->add_option("--imgsz", o->detector_imgsz,
                  "detector input size when the model's config.txt does not say (default 640)")
      ->check(Within(32, 8192));
  sub->add_option("--names", o->detector_names,
                  "detector class names when config.txt has none (comma separated)")
      ->delimiter(',');
  sub->add_option("--pipeline", o->pipeline,
                  "split: detector and pose on two threads with half the cores each; serial: "
                  "one thread, all cores")
      ->capture_default_str()
      ->check(CLI::IsMember({"split", "serial"}));
  sub->add_option("--warmup", o->warmup, "warm-up forward passes at load time")
      ->capture_default_str()
      ->check(Within(0, 1000));
  sub->add_flag("!--no-freeze", o->freeze, "do not torch::jit::freeze the models");
  sub->add_flag("--optimize", o->optimize, "also run torch::jit::optimize_for_inference");
  sub->add_option("--precision", o->precision,
                  "model precision: auto (the fastest this processor runs natively, kept only "
                  "when it agrees with fp32 on a built-in check at load time), fp32, bf16 (pose "
                  "and detector) or int8 (pose); see docs/models.md")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "fp32", "bf16", "int8"}));
  sub->add_flag("--pose-int8", o->pose_int8,
                "the same as --precision int8: the pose ViT's block linears in dynamic int8 "
                "(DINOv2 .pth checkpoints only; see docs/pose-models.md)");
  sub->add_flag("--pose-bf16", o->pose_bf16,
                "the same as --precision bf16: GEMMs in bfloat16 (the pose ViT from DINOv2 .pth "
                "checkpoints only; fast on CPUs with AVX512-BF16 or AMX; see docs/pose-models.md)");
}

}  // namespace doac

#endif  // DOAC_PERCEPTION_CLI_OPTIONS_H_
