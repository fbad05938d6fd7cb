// A native DINOv2 ViT/14 forward on ATen ops, plus the MLP head: the same
// function as the hub model (and as BuildVitClassifierScript), laid out for
// speed on CPU:
//   - every GEMM is torch::mm on contiguous operands (Debian's F.linear /
//     addmm and batched bmm paths are several times slower);
//   - attention runs as per-head 2-D GEMMs on a head-major copy of q, k, v;
//   - LayerScale and the 1/sqrt(head dim) scale are folded into the weights,
//     the patch bias into the position embedding;
//   - the position embedding is resampled once per input size and cached;
//   - the last block computes only the CLS token's output;
//   - a batch of crops runs as one pass (GEMMs over all tokens at once);
//   - optionally (Dinov2Options::int8) the block MLPs run as dynamic int8
//     GEMMs on libtorch's oneDNN quantized engine.
// Internal to src/perception and src/train (pulls in torch).
#ifndef DOAC_PERCEPTION_DINOV2_H_
#define DOAC_PERCEPTION_DINOV2_H_

#include <ATen/native/quantized/PackedParams.h>
#include <torch/script.h>

#include <map>
#include <mutex>
#include <tuple>
#include <vector>

#include "perception/vit_weights.h"

namespace doac {

struct Dinov2Options {
  torch::Device device = torch::kCPU;
  // Run the block GEMMs in bfloat16 (weights stored in bf16, activations cast
  // around each GEMM; attention, norms, softmax, GELU and the residual stay
  // float32). On AVX512-BF16 CPUs about 2x less CPU per single crop (see
  // notes/issue-6.md); logits move by up to ~0.1 on random weights.
  bool bf16 = false;
  // Run each block's MLP (fc1, fc2: two thirds of the block FLOPs) as
  // dynamic int8 GEMMs: weights quantised once per output channel
  // (symmetric, |w|max / 127); activations quantised on every call to uint8
  // over their min..max after each row (token) is scaled to max |x| = 1, so
  // in effect per token; int32 accumulation, float32 out, rows scaled back,
  // bias added in float32. Runs on libtorch's oneDNN quantized engine (the
  // only fast one in Debian's build, which has no FBGEMM; QNNPACK is 5-10x
  // slower). qkv and proj stay float32: quantising them too cost 3-5 points
  // of top-1 agreement with float32 on the random ViT-S/14, whose attention
  // pattern amplifies their errors (notes/issue-15-int8.md). The patch
  // embedding, attention, norms, softmax, GELU, residuals and the head stay
  // float32 too. CPU only; exclusive with bf16 (the constructor refuses
  // both). The packed weights are only read during a forward, so two
  // threads may run one model at once (Dinov2Test.Int8RunsFromTwoThreadsAtOnce).
  // `doac eval-pose --compare-int8` measures the agreement on your own crops
  // (docs/pose-models.md).
  bool int8 = false;
  // ATen intra-op threads while a forward runs on the CPU (restored after);
  // 0 leaves the process setting alone; -1 (the default) picks by the BLAS
  // the process loaded (LoadedBlas in runtime.h). With the OpenMP OpenBLAS
  // the GEMMs run on ATen's own threads: the process setting stays. With the
  // pthreads OpenBLAS the GEMMs run on OpenBLAS's own threads, and ATen's
  // OpenMP pool spinning beside them made a GEMM + bias add up to 4x slower
  // on 2 cores, so ATen is kept at 1 thread during the forward.
  int cpu_threads = -1;
};

class Dinov2 {
 public:
  // Validates the weights (doac::Error naming the bad key) and prepares the
  // fused, transposed (or int8-packed) copies on the device. Throws
  // doac::Error for int8 with bf16, int8 off the CPU, or a libtorch without
  // the oneDNN quantized engine.
  explicit Dinov2(const VitWeights& w, Dinov2Options opts = {});

  // x: float32 [N, 3, H, W], normalised RGB. Returns the final-norm CLS token
  // [N, D] (the backbone's output, what the head is trained on).
  torch::Tensor Features(const torch::Tensor& x);
  // The MLP head on features [N, D] -> logits [N, K]. Throws doac::Error
  // when the weights have no head.
  torch::Tensor Head(const torch::Tensor& features);
  // Head(Features(x)).
  torch::Tensor Logits(const torch::Tensor& x);

  const VitConfig& config() const { return cfg_; }
  int num_classes() const { return num_classes_; }

 private:
  using Packed = c10::intrusive_ptr<LinearPackedParamsBase>;
  // One linear of a block: float weights transposed [in, out] + bias, or
  // (int8) the packed quantised weight with its bias.
  struct Linear {
    torch::Tensor wt, b;
    Packed q;
  };
  struct Block {
    torch::Tensor n1_w, n1_b, n2_w, n2_b;
    Linear qkv, proj, fc1, fc2;
  };
  struct Layer {
    bool is_norm = false;
    bool act_after = false;
    torch::Tensor w, b;  // Linear: transposed [in, out]
  };

  torch::Tensor FeaturesImpl(const torch::Tensor& x);
  // Position embedding (+ patch bias) for an h_px x w_px input: [T, D] with
  // the CLS row (cls token + its position) first. Cached per grid.
  torch::Tensor TokenBias(int h_px, int w_px);
  // One block on tokens x [N*T, D], in place; `cls_only` returns [N, D].
  torch::Tensor RunBlock(const Block& b, torch::Tensor x, int n, int t, bool cls_only);
  torch::Tensor Mm(const torch::Tensor& a, const torch::Tensor& w) const;
  // a [rows, in] -> a @ wt + b [rows, out].
  torch::Tensor Apply(const Linear& l, const torch::Tensor& a) const;
  // The linear with fused weight w [out, in] and bias b: int8-packed, or
  // float32 / bf16 as the options ask.
  Linear MakeLinear(const torch::Tensor& w, const torch::Tensor& b, bool int8) const;

  VitConfig cfg_;
  Dinov2Options opts_;
  int num_classes_ = 0;
  torch::Tensor patch_wt_;                         // [3*14*14, D]
  torch::Tensor patch_b_, cls_token_, pos_embed_;  // float32 originals
  std::vector<Block> blocks_;
  torch::Tensor norm_w_, norm_b_;
  std::vector<Layer> head_;
  HeadActivation head_act_ = HeadActivation::kReLU;
  std::mutex cache_mu_;
  std::map<std::tuple<int, int, bool>, torch::Tensor> token_bias_;
};

// DINOv2's position embedding for an input of h_px x w_px pixels: the patch
// grid of pos_embed [1, 1+G*G, D] resampled by bicubic interpolation
// (A = -0.75, align_corners false, no antialias) with scale factors
// ((w_px/14 + 0.1)/G, (h_px/14 + 0.1)/G), exactly as the hub code calls it
// (including its w-before-h order, which matters only for non-square input).
// Returns [1, 1 + (h/14)*(w/14), D]; the input itself when no resampling is
// needed (square input of G*14 px).
torch::Tensor ResamplePosEmbed(const torch::Tensor& pos_embed, int h_px, int w_px, int patch = 14);

}  // namespace doac

#endif  // DOAC_PERCEPTION_DINOV2_H_
