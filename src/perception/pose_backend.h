// Internal (torch-visible) contract between the pose classifier front end
// (crop, resize, normalise, softmax, map names onto doac's canonical poses)
// and the engines that turn a batch of normalised crops into logits:
//   - a TorchScript module (LoadTorchScriptPoseBackend, torchscript_pose.cc), or
//   - a native DINOv2 ViT-S/14 + MLP head built from a torch.save checkpoint
//     (LoadNativePoseBackend, native_pose.cc).
// LoadPoseBackend picks one by file content. Only files in src/perception and
// src/train may include this header: it pulls in torch.
#ifndef DOAC_PERCEPTION_POSE_BACKEND_H_
#define DOAC_PERCEPTION_POSE_BACKEND_H_

#include <torch/script.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "perception/runtime.h"

namespace doac {

// What the front end needs to know to feed a backend and read its output.
struct PoseModelInfo {
  // One name per logit, in the model's own output order. Canonical pose names
  // (ParsePose in core/types.h) plus any names listed in extra_classes.
  std::vector<std::string> class_names;
  // Names in class_names that are not poses (e.g. "occluded", "negative").
  // They take part in the softmax, then are dropped and the 8 pose
  // probabilities are renormalised to sum to 1.
  std::vector<std::string> extra_classes;
  int input_size = 224;                                  // square crop side in pixels
  std::array<float, 3> mean = {0.485f, 0.456f, 0.406f};  // RGB, on 0..1 values
  std::array<float, 3> std = {0.229f, 0.224f, 0.225f};
};

class PoseBackend {
 public:
  virtual ~PoseBackend() = default;
  // nchw_normalised: float32 [N, 3, S, S] (S = info().input_size), RGB,
  // (x/255 - mean) / std, on the device given in RuntimeOptions.
  // Returns float32 logits [N, K] with K = info().class_names.size()
  // (any device; the caller moves them to the CPU).
  virtual torch::Tensor Logits(const torch::Tensor& nchw_normalised) = 0;
  virtual const PoseModelInfo& info() const = 0;
};

// A TorchScript classifier file. Metadata come from the extra file `doac.json`
// inside the model, or else from the sidecar `<path>.json`
// ({"class_names": [...], "extra_classes": [...], "input_size": 224,
//   "mean": [..3], "std": [..3]}). Throws doac::Error (one line naming the file)
// when the file is missing, not TorchScript, has no class names, or its
// output is not [N, K].
std::unique_ptr<PoseBackend> LoadTorchScriptPoseBackend(const std::string& path,
                                                        const RuntimeOptions& rt);

// A torch.save checkpoint (DINOv2 ViT-S/14 backbone + MLP head weights) run
// natively. Implemented in native_pose.cc. class_names_override, when not
// empty, replaces the class names stored in the checkpoint. rt.pose_int8
// turns on Dinov2Options::int8 (refused with DOAC_NATIVE_BF16=1 or off the
// CPU).
std::unique_ptr<PoseBackend> LoadNativePoseBackend(
    const std::string& pth_path, const RuntimeOptions& rt,
    const std::vector<std::string>& class_names_override);

// The same from a checkpoint already read (LoadVitCheckpoint): `--precision
// auto` builds its candidate and its float32 reference from one read of the
// file. pth_path names the file in messages and locates the sidecar.
struct VitCheckpoint;
std::unique_ptr<PoseBackend> NativePoseBackendFromCheckpoint(
    const VitCheckpoint& ck, const std::string& pth_path, const RuntimeOptions& rt,
    const std::vector<std::string>& class_names_override);

// TorchScript archives (a zip holding <name>/constants.pkl or
// <name>/code/) go to LoadTorchScriptPoseBackend; any other existing file
// (a .pth/.pt checkpoint from torch.save) goes to LoadNativePoseBackend.
// rt.pose_int8 (Dinov2Options::int8) works only on the native path: with a
// TorchScript file it is a doac::Error naming the file.
std::unique_ptr<PoseBackend> LoadPoseBackend(const std::string& path, const RuntimeOptions& rt);

}  // namespace doac

#endif  // DOAC_PERCEPTION_POSE_BACKEND_H_
