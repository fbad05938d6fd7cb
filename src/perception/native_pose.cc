// LoadNativePoseBackend (declared in pose_backend.h): a torch.save checkpoint
// run by the native DINOv2 forward.
#include "perception/native_pose.h"

#include <cstdlib>
#include <fstream>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "perception/checkpoint.h"
#include "perception/dinov2.h"
#include "perception/pose_backend.h"

namespace doac {
namespace {

class NativePoseBackend : public PoseBackend {
 public:
  NativePoseBackend(const VitWeights& w, const Dinov2Options& opts, PoseModelInfo info)
      : model_(w, opts), info_(std::move(info)) {}

  torch::Tensor Logits(const torch::Tensor& nchw_normalised) override {
    return model_.Logits(nchw_normalised);
  }
  const PoseModelInfo& info() const override { return info_; }

 private:
  Dinov2 model_;
  PoseModelInfo info_;
};

bool FileExists(const std::string& path) { return std::ifstream(path).good(); }

// Fills `info` from a `<checkpoint>.json` sidecar (same keys as doac.json).
void ReadSidecar(const std::string& path, PoseModelInfo* info) {
  Json j;
  try {
    j = Json::parse(ReadFile(path));
  } catch (const Json::exception& e) {
    throw Error(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  try {
    if (j.contains("class_names"))
      info->class_names = j.at("class_names").get<std::vector<std::string>>();
    if (j.contains("extra_classes")) {
      info->extra_classes = j.at("extra_classes").get<std::vector<std::string>>();
    }
    if (j.contains("input_size")) info->input_size = j.at("input_size").get<int>();
    if (j.contains("mean")) info->mean = j.at("mean").get<std::array<float, 3>>();
    if (j.contains("std")) info->std = j.at("std").get<std::array<float, 3>>();
  } catch (const Json::exception& e) {
    throw Error(path + ": bad metadata (" + std::string(e.what()) + ")");
  }
  if (info->input_size < 14) throw Error(path + ": input_size must be >= 14");
}

}  // namespace

bool NativeBf16FromEnv() {
  const char* v = std::getenv("DOAC_NATIVE_BF16");
  return v && std::string(v) == "1";
}

std::unique_ptr<PoseBackend> LoadNativePoseBackend(
    const std::string& pth_path, const RuntimeOptions& rt,
    const std::vector<std::string>& class_names_override) {
  return NativePoseBackendFromCheckpoint(LoadVitCheckpoint(pth_path), pth_path, rt,
                                         class_names_override);
}

std::unique_ptr<PoseBackend> NativePoseBackendFromCheckpoint(
    const VitCheckpoint& ck, const std::string& pth_path, const RuntimeOptions& rt,
    const std::vector<std::string>& class_names_override) {
  if (ck.weights.head.empty()) {
    throw Error(pth_path +
                ": no classifier head (numbered LayerNorm/Linear layers such as "
                "head.0, head.1, ...) next to the backbone");
  }
  PoseModelInfo info;
  const std::string sidecar = pth_path + ".json";
  if (FileExists(sidecar)) ReadSidecar(sidecar, &info);
  if (!ck.class_names.empty()) info.class_names = ck.class_names;
  if (!class_names_override.empty()) info.class_names = class_names_override;
  const int k = ck.weights.num_classes();
  if (info.class_names.empty()) {
    throw Error(pth_path +
                ": the checkpoint names no classes; write them, in the model's output order, "
                "into " +
                sidecar + " ({\"class_names\": [...]})");
  }
  if (static_cast<int>(info.class_names.size()) != k) {
    throw Error(pth_path + ": " + std::to_string(info.class_names.size()) +
                " class names for a head with " + std::to_string(k) + " outputs");
  }
  Dinov2Options opts;
  opts.device = ParseDevice(rt.device);
  opts.bf16 = rt.pose_bf16 || (rt.pose_bf16_from_env && NativeBf16FromEnv());
  opts.int8 = rt.pose_int8;
  if (opts.int8 && opts.bf16) {
    throw Error(pth_path +
                ": --pose-int8 and --pose-bf16 (or DOAC_NATIVE_BF16=1) exclude each other");
  }
  if (opts.int8 && !opts.device.is_cpu()) {
    throw Error(pth_path + ": --pose-int8 runs on the CPU only (--device " + rt.device + ")");
  }
  auto backend = std::make_unique<NativePoseBackend>(ck.weights, opts, std::move(info));
  torch::Tensor probe =
      torch::zeros({1, 3, backend->info().input_size, backend->info().input_size});
  for (int i = 0; i < rt.warmup; ++i) backend->Logits(probe);
  return backend;
}

}  // namespace doac
