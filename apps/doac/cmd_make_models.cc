// doac make-models: writes demo model files with RANDOM weights, so trace,
// bench and the simulator can be tried without trained models. Nothing they
// output means anything about real animals.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "perception/fixture_models.h"

namespace doac::app {
namespace cmd_make_models {

struct MakeModelsArgs {
  std::string out;
  uint64_t seed = 0;
  int vit_depth = 12;
  std::string scale = "n";
};

// The MMLA species the paper's detector was trained on.
const std::vector<std::string> kSpecies = {"plains_zebra",  "grevys_zebra",   "reticulated_giraffe",
                                           "masai_giraffe", "persian_onager", "african_wild_dog"};

constexpr const char* kReadme =
    "Demo models written by `doac make-models`. RANDOM WEIGHTS: they have the\n"
    "file formats (and, for the ViT, the cost) of real models but have learnt\n"
    "nothing. Never use them to fly or to judge results.\n"
    "\n"
    "yolo11<scale>_random.torchscript\n"
    "                         YOLO11 architecture (ultralytics export format, 640 px,\n"
    "                         config.txt with the 6 MMLA species): real detector cost.\n"
    "vit_s14_pose_random.pt   DINOv2 ViT-S/14 + MLP head pose classifier, TorchScript\n"
    "                         with doac.json (8 classes, published order), 224 px.\n"
    "vit_s14_pose_random.pth  The same weights as a torch.save checkpoint (backbone. and\n"
    "                         head. keys, class_names): the native DINOv2 forward,\n"
    "                         doac's fastest CPU path (see docs/models.md).\n"
    "yolo11<scale>_boxes.torchscript\n"
    "                         The same random YOLO11, run in full, whose output always\n"
    "                         holds one fixed box: a detector's cost with a detection,\n"
    "                         so that benchmarks also run the pose classifier.\n"
    "red_blob_detector.torchscript\n"
    "                         A detector in the ultralytics export format (640 px,\n"
    "                         config.txt) that boxes red pixels: one class-0 box\n"
    "                         around every pixel with R > 0.5 and G, B < 0.5.\n";

void RunMakeModels(const MakeModelsArgs& a) {
  MakeDirs(a.out);
  const std::string vit = a.out + "/vit_s14_pose_random.pt";
  WriteRandomVitClassifier(vit, a.seed, a.vit_depth);
  std::printf("wrote %s (random weights)\n", vit.c_str());
  const std::string pth = a.out + "/vit_s14_pose_random.pth";
  WriteRandomVitCheckpoint(pth, a.seed, a.vit_depth);
  std::printf("wrote %s (the same weights, checkpoint)\n", pth.c_str());
  const std::string yolo = a.out + "/yolo11" + a.scale + "_random.torchscript";
  WriteRandomYolo11(yolo, a.scale[0], kSpecies, 640, a.seed);
  std::printf("wrote %s (random weights)\n", yolo.c_str());
  // One animal near the middle of a 16:9 frame letterboxed to 640x360.
  const std::string boxes = a.out + "/yolo11" + a.scale + "_boxes.torchscript";
  WriteRandomYolo11WithBoxes(boxes, a.scale[0], kSpecies, {{250, 300, 120, 80, 0, 0.9f}}, 640,
                             a.seed);
  std::printf("wrote %s (random weights + 1 fixed box)\n", boxes.c_str());
  const std::string blob = a.out + "/red_blob_detector.torchscript";
  WriteRedBlobDetector(blob, {"animal"}, 640);
  std::printf("wrote %s (boxes red pixels)\n", blob.c_str());
  WriteFileAtomic(a.out + "/README.txt", kReadme);
}

void Setup(CLI::App& app) {
  auto args = std::make_shared<MakeModelsArgs>();
  auto* sub = app.add_subcommand("make-models",
                                 "Write demo model files with RANDOM weights (for trying doac)");
  sub->add_option("--out", args->out, "folder to write into")->required();
  sub->add_option("--scale", args->scale, "YOLO11 scale")
      ->capture_default_str()
      ->check(CLI::IsMember({"n", "s", "m", "l", "x"}));
  sub->add_option("--seed", args->seed, "random seed")
      ->capture_default_str()
      ->check(Within(0, 1.8e19));
  sub->add_option("--vit-depth", args->vit_depth, "ViT blocks (12 = real ViT-S/14 cost)")
      ->capture_default_str()
      ->check(CLI::Range(1, 12));
  sub->callback([args] { RunMakeModels(*args); });
}

}  // namespace cmd_make_models

DOAC_COMMAND(make_models, cmd_make_models::Setup);

}  // namespace doac::app
