#include "perception/dinov2.h"

#include <ATen/Parallel.h>
#include <ATen/core/dispatch/Dispatcher.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "perception/runtime.h"

namespace doac {
namespace {

constexpr int kHeadDim = 64;

// Sets ATen's intra-op threads for one forward and restores them after.
class CpuThreadsGuard {
 public:
  CpuThreadsGuard(int threads, const torch::Device& device) {
    if (threads <= 0 || !device.is_cpu()) return;
    prev_ = at::get_num_threads();
    if (prev_ != threads)
      at::set_num_threads(threads);
    else
      prev_ = 0;
  }
  ~CpuThreadsGuard() {
    if (prev_ > 0) at::set_num_threads(prev_);
  }
  CpuThreadsGuard(const CpuThreadsGuard&) = delete;
  CpuThreadsGuard& operator=(const CpuThreadsGuard&) = delete;

 private:
  int prev_ = 0;
};

// The int8 weight of a float [out, in] matrix: symmetric per output channel.
torch::Tensor QuantizeWeight(const torch::Tensor& w) {
  torch::Tensor scales = (w.abs().amax(1) / 127.0).clamp_min(1e-12).to(torch::kDouble);
  torch::Tensor zeros = torch::zeros({w.size(0)}, torch::kLong);
  return at::quantize_per_channel(w, scales, zeros, /*axis=*/0, at::kQInt8);
}

// Prepacks for dynamic int8 on oneDNN. The quantized engine is process-wide
// state, so it is set (and restored) under a lock; the packed weight keeps
// its engine, so later calls do not depend on it.
c10::intrusive_ptr<LinearPackedParamsBase> PackInt8(const torch::Tensor& w) {
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  auto& ctx = at::globalContext();
  const auto& engines = ctx.supportedQEngines();
  if (std::find(engines.begin(), engines.end(), at::QEngine::ONEDNN) == engines.end()) {
    throw Error("int8: this libtorch has no oneDNN quantized engine");
  }
  static const auto prepack = c10::Dispatcher::singleton()
                                  .findSchemaOrThrow("quantized::linear_prepack", "")
                                  .typed<c10::intrusive_ptr<LinearPackedParamsBase>(
                                      at::Tensor, c10::optional<at::Tensor>)>();
  const at::QEngine prev = ctx.qEngine();
  ctx.setQEngine(at::QEngine::ONEDNN);
  c10::intrusive_ptr<LinearPackedParamsBase> packed;
  try {
    packed = prepack.call(QuantizeWeight(w), c10::nullopt);
  } catch (...) {
    ctx.setQEngine(prev);
    throw;
  }
  ctx.setQEngine(prev);
  return packed;
}

}  // namespace

torch::Tensor ResamplePosEmbed(const torch::Tensor& pos_embed, int h_px, int w_px, int patch) {
  const int64_t n = pos_embed.size(1) - 1, d = pos_embed.size(2);
  const int64_t g = static_cast<int64_t>(std::lround(std::sqrt(static_cast<double>(n))));
  if (g * g != n) throw Error("pos_embed: " + std::to_string(n) + " patch positions, not a square");
  const int h0 = h_px / patch, w0 = w_px / patch;
  if (h0 * w0 == n && h_px == w_px) return pos_embed;
  torch::Tensor grid = pos_embed.narrow(1, 1, n).reshape({1, g, g, d}).permute({0, 3, 1, 2});
  // The hub code passes (w-scale, h-scale) for (dim 2, dim 3); the output grid
  // is (w0, h0), flattened row-major.
  const std::vector<double> scales = {(w0 + 0.1) / g, (h0 + 0.1) / g};
  grid = at::upsample_bicubic2d(grid, c10::nullopt, /*align_corners=*/false, scales);
  if (grid.size(2) != w0 || grid.size(3) != h0) {
    throw Error("pos_embed: bicubic resampling gave " + std::to_string(grid.size(2)) + "x" +
                std::to_string(grid.size(3)) + " for a " + std::to_string(w0) + "x" +
                std::to_string(h0) + " grid");
  }
  grid = grid.permute({0, 2, 3, 1}).reshape({1, -1, d});
  return torch::cat({pos_embed.narrow(1, 0, 1), grid}, 1);
}

Dinov2::Dinov2(const VitWeights& w, Dinov2Options opts) : cfg_(w.config), opts_(opts) {
  if (opts_.int8 && opts_.bf16) throw Error("DINOv2 options: int8 and bf16 exclude each other");
  if (opts_.int8 && !opts_.device.is_cpu())
    throw Error("DINOv2 options: int8 runs on the CPU only");
  ValidateVitWeights(w, "DINOv2 weights");
  if (opts_.cpu_threads < 0) opts_.cpu_threads = LoadedBlas().shares_omp_pool ? 0 : 1;
  torch::NoGradGuard no_grad;
  const auto dev = opts_.device;
  const int64_t d = cfg_.embed_dim;
  auto on = [&](const torch::Tensor& t) { return t.to(dev, torch::kFloat32).contiguous(); };
  patch_wt_ = on(w.patch_w.reshape({d, -1}).t());
  patch_b_ = on(w.patch_b);
  cls_token_ = on(w.cls_token);
  pos_embed_ = on(w.pos_embed);
  // q rows get the attention scale 1/sqrt(64); LayerScale folds into the
  // projections that feed the residual.
  torch::Tensor q_scale = torch::ones({3 * d});
  q_scale.narrow(0, 0, d).fill_(1.0 / std::sqrt(static_cast<double>(kHeadDim)));
  for (const VitBlock& b : w.blocks) {
    Block k;
    k.n1_w = on(b.norm1_w), k.n1_b = on(b.norm1_b);
    // Under int8 only the MLP is quantised: int8 errors in qkv and proj
    // move the attention pattern, which amplifies them (Dinov2Options::int8).
    k.qkv = MakeLinear(b.qkv_w * q_scale.unsqueeze(1), b.qkv_b * q_scale, /*int8=*/false);
    k.proj = MakeLinear(b.proj_w * b.ls1.unsqueeze(1), b.proj_b * b.ls1, /*int8=*/false);
    k.n2_w = on(b.norm2_w), k.n2_b = on(b.norm2_b);
    k.fc1 = MakeLinear(b.fc1_w, b.fc1_b, opts_.int8);
    k.fc2 = MakeLinear(b.fc2_w * b.ls2.unsqueeze(1), b.fc2_b * b.ls2, opts_.int8);
    blocks_.push_back(std::move(k));
  }
  norm_w_ = on(w.norm_w), norm_b_ = on(w.norm_b);
  for (const HeadLayer& l : w.head) {
    Layer k;
    k.is_norm = l.kind == HeadLayer::kLayerNorm;
    k.act_after = l.activation_after;
    k.w = k.is_norm ? on(l.weight) : on(l.weight.t());
    k.b = on(l.bias);
    head_.push_back(std::move(k));
  }
  head_act_ = w.head_activation;
  num_classes_ = w.num_classes();
}

Dinov2::Linear Dinov2::MakeLinear(const torch::Tensor& w, const torch::Tensor& b, bool int8) const {
  Linear l;
  if (int8) {
    l.q = PackInt8(w.to(torch::kFloat32).contiguous());
    l.b = b.to(torch::kFloat32).contiguous();  // added after the row scaling (Apply)
    return l;
  }
  const auto dtype = opts_.bf16 ? torch::kBFloat16 : torch::kFloat32;
  l.wt = w.t().to(opts_.device, dtype).contiguous();
  l.b = b.to(opts_.device, torch::kFloat32).contiguous();
  return l;
}

torch::Tensor Dinov2::Mm(const torch::Tensor& a, const torch::Tensor& w) const {
  if (w.scalar_type() == torch::kFloat32) return torch::mm(a, w);
  return torch::mm(a.to(w.scalar_type()), w).to(torch::kFloat32);
}

torch::Tensor Dinov2::Apply(const Linear& l, const torch::Tensor& a) const {
  if (l.q) {
    // Each row scaled to max |x| = 1 before the per-tensor activation
    // quantisation and scaled back after: in effect one quantisation step
    // per token, so a token with large activations does not coarsen the
    // others (about half the int8 error on the random ViT). One extra row
    // holding -1 and 1 pins the range the quantiser sees to [-1, 1]: the
    // same scale and zero point on every call. oneDNN bakes the scale into
    // the primitive that quantises the input, and caches one primitive per
    // distinct scale (up to 1024 of them): without the pin, memory grew by
    // megabytes per call and every call paid for a new primitive.
    const int64_t rows = a.size(0);
    torch::Tensor r = a.abs().amax(1, /*keepdim=*/true).clamp_min_(1e-12);
    torch::Tensor xn = torch::empty({rows + 1, a.size(1)}, a.options());
    torch::Tensor head = xn.narrow(0, 0, rows);
    at::div_out(head, a, r);
    torch::Tensor pin = xn.select(0, rows);
    pin.zero_();
    pin.narrow(0, 0, 1).fill_(-1.0);
    pin.narrow(0, 1, 1).fill_(1.0);
    torch::Tensor y = l.q->apply_dynamic(xn, /*reduce_range=*/false).narrow(0, 0, rows);
    y.mul_(r).add_(l.b);
    return y;
  }
  torch::Tensor y = Mm(a, l.wt);
  y.add_(l.b);
  return y;
}

torch::Tensor Dinov2::TokenBias(int h_px, int w_px) {
  const int p = cfg_.patch;
  // The hub code skips resampling only for square input of the training grid,
  // so squareness is part of the key.
  const auto key = std::make_tuple(h_px / p, w_px / p, h_px == w_px);
  std::lock_guard<std::mutex> lock(cache_mu_);
  auto it = token_bias_.find(key);
  if (it != token_bias_.end()) return it->second;
  torch::NoGradGuard no_grad;
  torch::Tensor bias = ResamplePosEmbed(pos_embed_, h_px, w_px, p)[0].clone();
  bias.narrow(0, 1, bias.size(0) - 1).add_(patch_b_);
  bias[0].add_(cls_token_[0][0]);
  token_bias_.emplace(key, bias);
  return bias;
}

torch::Tensor Dinov2::RunBlock(const Block& b, torch::Tensor x, int n, int t, bool cls_only) {
  const int64_t d = cfg_.embed_dim, heads = cfg_.heads;
  const double eps = cfg_.ln_eps;
  torch::Tensor h = at::layer_norm(x, {d}, b.n1_w, b.n1_b, eps);
  torch::Tensor qkv = Apply(b.qkv, h);
  // Head-major copy: every (part, head, crop) slice below is a contiguous
  // [t, 64] matrix, which keeps the small GEMMs on the fast path.
  torch::Tensor hm = qkv.view({n, t, 3, heads, kHeadDim}).permute({2, 3, 0, 1, 4}).contiguous();
  torch::Tensor q = hm[0], k = hm[1], v = hm[2];  // [heads, n, t, 64]
  torch::Tensor attn_out;                         // [rows, d], heads side by side
  if (!cls_only) {
    torch::Tensor o = torch::empty({heads, n, t, kHeadDim}, x.options());
    torch::Tensor s = torch::empty({heads, t, t}, x.options());
    for (int i = 0; i < n; ++i) {
      for (int64_t j = 0; j < heads; ++j) {
        torch::Tensor sj = s[j];
        at::mm_out(sj, q[j][i], k[j][i].t());
      }
      torch::Tensor p = torch::softmax(s, -1);
      for (int64_t j = 0; j < heads; ++j) {
        torch::Tensor oj = o[j][i];
        at::mm_out(oj, p[j], v[j][i]);
      }
    }
    attn_out = o.permute({1, 2, 0, 3}).reshape({n * t, d});
  } else {
    // Only the CLS token's output is read after the last block.
    torch::Tensor o = torch::empty({n, heads, 1, kHeadDim}, x.options());
    for (int i = 0; i < n; ++i) {
      for (int64_t j = 0; j < heads; ++j) {
        torch::Tensor p = torch::softmax(torch::mm(q[j][i].narrow(0, 0, 1), k[j][i].t()), -1);
        torch::Tensor oj = o[i][j];
        at::mm_out(oj, p, v[j][i]);
      }
    }
    attn_out = o.view({n, d});
    x = x.view({n, t, d}).select(1, 0).contiguous();
  }
  x.add_(Apply(b.proj, attn_out));
  h = at::layer_norm(x, {d}, b.n2_w, b.n2_b, eps);
  torch::Tensor f = Apply(b.fc1, h);
  at::gelu_(f);
  x.add_(Apply(b.fc2, f));
  return x;
}

torch::Tensor Dinov2::FeaturesImpl(const torch::Tensor& input) {
  const int p = cfg_.patch;
  const int64_t d = cfg_.embed_dim;
  if (input.dim() != 4 || input.size(1) != 3 || input.size(2) < p || input.size(3) < p) {
    throw Error("DINOv2 input: expected [N, 3, H, W] with H, W >= 14");
  }
  torch::Tensor x = input.to(opts_.device, torch::kFloat32);
  const int n = static_cast<int>(x.size(0));
  const int hp = static_cast<int>(x.size(2)) / p, wp = static_cast<int>(x.size(3)) / p;
  const int t = 1 + hp * wp;
  // The 14x14 stride-14 convolution as one GEMM over all patches.
  x = x.narrow(2, 0, hp * p).narrow(3, 0, wp * p);
  torch::Tensor patches =
      x.reshape({n, 3, hp, p, wp, p}).permute({0, 2, 4, 1, 3, 5}).reshape({n * hp * wp, -1});
  torch::Tensor tokens = torch::empty({n, t, d}, x.options());
  tokens.narrow(1, 1, t - 1).copy_(torch::mm(patches, patch_wt_).view({n, t - 1, d}));
  tokens.select(1, 0).zero_();
  tokens.add_(TokenBias(static_cast<int>(input.size(2)), static_cast<int>(input.size(3))));
  torch::Tensor h = tokens.view({n * t, d});
  for (size_t i = 0; i < blocks_.size(); ++i) {
    h = RunBlock(blocks_[i], h, n, t, /*cls_only=*/i + 1 == blocks_.size());
  }
  return at::layer_norm(h, {d}, norm_w_, norm_b_, cfg_.ln_eps);
}

torch::Tensor Dinov2::Features(const torch::Tensor& x) {
  torch::InferenceMode guard;
  CpuThreadsGuard threads(opts_.cpu_threads, opts_.device);
  return FeaturesImpl(x);
}

torch::Tensor Dinov2::Head(const torch::Tensor& features) {
  if (head_.empty()) throw Error("DINOv2 weights: no classifier head");
  torch::InferenceMode guard;
  torch::Tensor f = features.to(opts_.device, torch::kFloat32);
  for (const Layer& l : head_) {
    if (l.is_norm) {
      f = at::layer_norm(f, {l.w.size(0)}, l.w, l.b, 1e-5);  // nn.LayerNorm default
      continue;
    }
    f = torch::mm(f, l.w);
    f.add_(l.b);
    if (l.act_after) f = head_act_ == HeadActivation::kGELU ? torch::gelu(f) : torch::relu(f);
  }
  return f;
}

torch::Tensor Dinov2::Logits(const torch::Tensor& x) {
  if (head_.empty()) throw Error("DINOv2 weights: no classifier head");
  torch::InferenceMode guard;
  CpuThreadsGuard threads(opts_.cpu_threads, opts_.device);
  return Head(FeaturesImpl(x));
}

}  // namespace doac
