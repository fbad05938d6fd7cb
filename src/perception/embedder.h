// Appearance embeddings from a TorchScript model (`doac identify --model`,
// e.g. a user's exported MegaDescriptor): a crop in, one L2-normalised
// vector out, compared by cosine similarity (identify/embedding_match.h).
// Torch-free: the model runs behind this interface.
//
// The model file: a TorchScript module whose forward takes float
// [N, 3, S, S] (RGB, normalised by mean / std) and returns [N, D] (or a
// tuple whose first element is that). S, mean and std come from an optional
// extra file doac.json inside the model, {"input_size": 224, "mean": [..],
// "std": [..]}; without one, 224 and ImageNet's.
//
//   std::unique_ptr<Embedder> e = LoadEmbedder("mega.torchscript", {});
//   std::vector<float> v = e->Embed(crop);  // e->dim() values, norm 1
#ifndef DOAC_PERCEPTION_EMBEDDER_H_
#define DOAC_PERCEPTION_EMBEDDER_H_

#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace doac {

struct EmbedderOptions {
  std::string device = "cpu";  // "cpu", "cuda", "cuda:1"
};

class Embedder {
 public:
  virtual ~Embedder() = default;
  // The embedding of a BGR crop (resized to the model's input): dim()
  // values of unit L2 norm. Throws doac::Error naming the model file, in
  // one line, when the forward fails or gives a non-finite or zero vector.
  virtual std::vector<float> Embed(const cv::Mat& bgr) = 0;
  virtual int dim() const = 0;
  virtual int input_size() const = 0;
};

// Loads and checks the model: one forward on a grey probe must return
// [1, D]. Throws doac::Error "<path>: <what is wrong>" (one line) for a
// missing file, a file that is not TorchScript, a bad doac.json, a forward
// that fails, or an output of another shape.
std::unique_ptr<Embedder> LoadEmbedder(const std::string& path, const EmbedderOptions& opts);

}  // namespace doac

#endif  // DOAC_PERCEPTION_EMBEDDER_H_
