// TorchScript pose classifiers, and the choice between TorchScript and a
// native checkpoint (pose_backend.h).
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "perception/model_files.h"
#include "perception/pose_backend.h"
#include "perception/script_util.h"

namespace doac {
namespace {

bool Exists(const std::string& path) { return static_cast<bool>(std::ifstream(path)); }

// Crop sides a pose model may ask for: at least one ViT patch, at most a
// size whose probe tensor still fits in memory comfortably.
constexpr int kMinInputSize = 14;
constexpr int kMaxInputSize = 4096;

// doac.json inside the model, else <path>.json, else <path minus extension>.json.
PoseModelInfo ReadPoseMeta(const std::string& path, const std::string& embedded) {
  if (!embedded.empty()) return ParsePoseMeta(embedded, path + ": doac.json");
  std::vector<std::string> sidecars = {path + ".json"};
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
    sidecars.push_back(path.substr(0, dot) + ".json");
  for (const auto& s : sidecars)
    if (Exists(s)) return ParsePoseMeta(ReadFile(s), s);
  throw Error(path + ": no class names (no doac.json inside the model and no sidecar " +
              sidecars[0] + "); refusing to guess the pose order");
}

class TorchScriptPoseBackend : public PoseBackend {
 public:
  TorchScriptPoseBackend(const std::string& path, const RuntimeOptions& rt) : path_(path) {
    std::unordered_map<std::string, std::string> extra = {{"doac.json", ""}};
    torch::jit::Module m = LoadScriptModule(path, rt, &extra);
    info_ = ReadPoseMeta(path, extra["doac.json"]);
    // A crop smaller than one 14-pixel ViT patch makes libtorch crash, not
    // throw; refuse it here, as the native path does.
    if (info_.input_size < kMinInputSize || info_.input_size > kMaxInputSize) {
      throw Error(path + ": doac.json \"input_size\" " + std::to_string(info_.input_size) +
                  " is outside [" + std::to_string(kMinInputSize) + ", " +
                  std::to_string(kMaxInputSize) + "] px");
    }
    module_ = PrepareOrKeep(std::move(m), rt, path);
    const int s = info_.input_size;
    const torch::Tensor x =
        torch::zeros({1, 3, s, s}, torch::TensorOptions().device(ParseDevice(rt.device)));
    for (int i = 0; i < std::max(1, rt.warmup); ++i) {
      const torch::Tensor y = RunForward(&module_, x, path);
      if (i == 0) CheckLogits(y, path);
    }
  }

  torch::Tensor Logits(const torch::Tensor& x) override {
    return RunForward(&module_, x, path_);  // errors name the file
  }
  const PoseModelInfo& info() const override { return info_; }

 private:
  void CheckLogits(const torch::Tensor& y, const std::string& path) const {
    const int64_t k = static_cast<int64_t>(info_.class_names.size());
    if (y.dim() != 2 || y.size(0) != 1 || y.size(1) != k) {
      throw Error(path + ": output shape " + ShapeString(y) + " for a [1,3," +
                  std::to_string(info_.input_size) + "," + std::to_string(info_.input_size) +
                  "] input; expected [1," + std::to_string(k) + "] (one logit per class name)");
    }
  }

  std::string path_;
  torch::jit::Module module_;
  PoseModelInfo info_;
};

}  // namespace

std::unique_ptr<PoseBackend> LoadTorchScriptPoseBackend(const std::string& path,
                                                        const RuntimeOptions& rt) {
  return std::make_unique<TorchScriptPoseBackend>(path, rt);
}

std::unique_ptr<PoseBackend> LoadPoseBackend(const std::string& path, const RuntimeOptions& rt) {
  if (!Exists(path)) throw Error(path + ": cannot open pose model file");
  if (IsTorchScriptFile(path)) {
    if (rt.pose_int8 || rt.pose_bf16) {
      throw Error(path + (rt.pose_int8 ? ": --pose-int8" : ": --pose-bf16") +
                  " needs the native DINOv2 .pth checkpoint, not a TorchScript file");
    }
    return LoadTorchScriptPoseBackend(path, rt);
  }
  return LoadNativePoseBackend(path, rt, {});
}

}  // namespace doac
