#include "perception/embedder.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "core/config.h"
#include "core/error.h"
#include "perception/model_error.h"
#include "perception/runtime.h"
#include "perception/script_util.h"

namespace doac {
namespace {

class TorchScriptEmbedder : public Embedder {
 public:
  TorchScriptEmbedder(const std::string& path, const EmbedderOptions& opts) : path_(path) {
    RuntimeOptions rt;
    rt.device = opts.device;
    device_ = ParseDevice(opts.device);
    std::unordered_map<std::string, std::string> extra{{"doac.json", ""}};
    module_ = PrepareOrKeep(LoadScriptModule(path, rt, &extra), rt, path);
    if (!extra["doac.json"].empty()) ReadMeta(extra["doac.json"]);
    const torch::Tensor y = Forward(torch::zeros({1, 3, size_, size_}));
    if (y.dim() != 2 || y.size(0) != 1 || y.size(1) < 1) {
      throw Error(path_ + ": output shape " + ShapeString(y) + " for a [1, 3, " +
                  std::to_string(size_) + ", " + std::to_string(size_) +
                  "] input; an embedding model returns [N, D]");
    }
    dim_ = static_cast<int>(y.size(1));
  }

  std::vector<float> Embed(const cv::Mat& bgr) override {
    if (bgr.empty()) throw Error(path_ + ": empty crop");
    cv::Mat rgb, f;
    cv::resize(bgr, rgb, cv::Size(size_, size_), 0, 0, cv::INTER_AREA);
    cv::cvtColor(rgb, rgb, bgr.channels() == 1 ? cv::COLOR_GRAY2RGB : cv::COLOR_BGR2RGB);
    rgb.convertTo(f, CV_32FC3, 1.0 / 255);
    torch::Tensor x = torch::from_blob(f.data, {1, size_, size_, 3}, torch::kFloat32)
                          .permute({0, 3, 1, 2})
                          .contiguous();
    const torch::Tensor mean = torch::tensor(std::vector<float>(mean_.begin(), mean_.end()));
    const torch::Tensor stdv = torch::tensor(std::vector<float>(std_.begin(), std_.end()));
    x = (x - mean.view({1, 3, 1, 1})) / stdv.view({1, 3, 1, 1});
    torch::Tensor y = Forward(x);
    if (y.dim() != 2 || y.size(0) != 1 || y.size(1) != dim_) {
      throw Error(path_ + ": output shape " + ShapeString(y) + ", expected [1, " +
                  std::to_string(dim_) + "]");
    }
    y = y.to(torch::kCPU, torch::kFloat32).contiguous();
    const float n = y.norm().item<float>();
    if (!std::isfinite(n) || n <= 0) throw Error(path_ + ": the embedding is zero or not finite");
    y = y / n;
    const float* p = y.data_ptr<float>();
    return std::vector<float>(p, p + dim_);
  }
  int dim() const override { return dim_; }
  int input_size() const override { return static_cast<int>(size_); }

 private:
  torch::Tensor Forward(const torch::Tensor& x) {
    return RunForward(&module_, x.to(device_), path_);
  }
  void ReadMeta(const std::string& text) {
    Json j;
    try {
      j = Json::parse(text);
    } catch (const std::exception& e) {
      throw Error(path_ + ": doac.json is not JSON: " + ErrorLine(e.what()));
    }
    if (!j.is_object()) throw Error(path_ + ": doac.json must be an object");
    if (j.contains("input_size")) {
      if (!j["input_size"].is_number_integer() || j["input_size"].get<int>() < 8 ||
          j["input_size"].get<int>() > 4096) {
        throw Error(path_ + ": doac.json \"input_size\" must be an integer in [8, 4096]");
      }
      size_ = j["input_size"].get<int>();
    }
    for (const char* k : {"mean", "std"}) {
      if (!j.contains(k)) continue;
      const Json& v = j[k];
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
          !v[2].is_number()) {
        throw Error(path_ + ": doac.json \"" + k + "\" must be three numbers");
      }
      std::array<float, 3>& dst = std::string(k) == "mean" ? mean_ : std_;
      for (int c = 0; c < 3; ++c) dst[c] = v[c].get<float>();
    }
    for (float s : std_) {
      if (!(s > 0)) throw Error(path_ + ": doac.json \"std\" must be positive");
    }
  }

  std::string path_;
  torch::Device device_ = torch::kCPU;
  torch::jit::Module module_;
  int64_t size_ = 224;
  std::array<float, 3> mean_{0.485f, 0.456f, 0.406f}, std_{0.229f, 0.224f, 0.225f};
  int dim_ = 0;
};

}  // namespace

std::unique_ptr<Embedder> LoadEmbedder(const std::string& path, const EmbedderOptions& opts) {
  return std::make_unique<TorchScriptEmbedder>(path, opts);
}

}  // namespace doac
