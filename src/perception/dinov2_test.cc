#include "perception/dinov2.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "core/error.h"
#include "perception/perceiver.h"
#include "perception/vit_script.h"

namespace doac {
namespace {

double MaxAbsDiff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

torch::Tensor Input(int n, int h, int w, uint64_t seed) {
  auto gen = at::detail::createCPUGenerator(seed);
  return torch::randn({n, 3, h, w}, gen);
}

torch::Tensor ScriptCall(torch::jit::Module& m, const std::string& method, const torch::Tensor& x) {
  torch::NoGradGuard no_grad;
  return m.get_method(method)({x}).toTensor();
}

// The reference and the native model on one set of random weights.
struct Pair {
  explicit Pair(VitWeights w, Dinov2Options opts = {})
      : weights(std::move(w)), script(BuildVitClassifierScript(weights)), native(weights, opts) {}
  VitWeights weights;
  torch::jit::Module script;
  Dinov2 native;
};

TEST(Dinov2Test, MatchesReferenceAt224) {
  Pair p(RandomVitWeights(VitSize::kSmall, 8, 1, /*depth=*/2));
  torch::Tensor x = Input(2, 224, 224, 7);
  torch::Tensor ref = ScriptCall(p.script, "forward", x);
  torch::Tensor got = p.native.Logits(x);
  ASSERT_EQ(got.sizes(), (std::vector<int64_t>{2, 8}));
  EXPECT_LT(MaxAbsDiff(got, ref), 1e-4);
  // Not trivially equal: the logits vary across crops and classes.
  EXPECT_GT(ref.std().item<double>(), 0.1);
  EXPECT_GT(MaxAbsDiff(ref[0], ref[1]), 1e-2);
  EXPECT_LT(MaxAbsDiff(p.native.Features(x), ScriptCall(p.script, "features", x)), 1e-4);
}

TEST(Dinov2Test, MatchesReferenceAt322WithResampledPositions) {
  Pair p(RandomVitWeights(VitSize::kSmall, 8, 2, /*depth=*/2));
  torch::Tensor x = Input(1, 322, 322, 8);
  torch::Tensor ref = ScriptCall(p.script, "forward", x);
  EXPECT_LT(MaxAbsDiff(p.native.Logits(x), ref), 1e-4);
}

TEST(Dinov2Test, MatchesReferenceOnNonSquareAndRaggedInput) {
  Pair p(RandomVitWeights(VitSize::kSmall, 5, 3, /*depth=*/1));
  // 518x524 has the training grid (37x37) but is not square: the hub code
  // still resamples it (by a factor 37.1/37).
  for (auto hw : {std::make_pair(224, 280), std::make_pair(230, 200), std::make_pair(518, 518),
                  std::make_pair(518, 524)}) {
    torch::Tensor x = Input(1, hw.first, hw.second, 9);
    torch::Tensor ref = ScriptCall(p.script, "forward", x);
    EXPECT_LT(MaxAbsDiff(p.native.Logits(x), ref), 1e-4) << hw.first << "x" << hw.second;
  }
}

TEST(Dinov2Test, BatchGivesTheSameAnswerAsSingleCrops) {
  Pair p(RandomVitWeights(VitSize::kSmall, 8, 4, /*depth=*/2));
  torch::Tensor x = Input(3, 224, 224, 10);
  torch::Tensor batch = p.native.Logits(x);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(MaxAbsDiff(batch[i], p.native.Logits(x.narrow(0, i, 1))[0]), 1e-5);
  }
}

TEST(Dinov2Test, BaseAndLargeSizesMatchReference) {
  for (VitSize size : {VitSize::kBase, VitSize::kLarge}) {
    Pair p(RandomVitWeights(size, 4, 5, /*depth=*/1, {64}));
    torch::Tensor x = Input(1, 224, 224, 11);
    EXPECT_LT(MaxAbsDiff(p.native.Logits(x), ScriptCall(p.script, "forward", x)), 1e-4)
        << VitSizeName(size);
    EXPECT_EQ(p.native.Features(x).size(1), p.weights.config.embed_dim);
  }
}

TEST(Dinov2Test, FullVitSmallMatchesReference) {
  Pair p(RandomVitWeights(VitSize::kSmall, 8, 6));
  ASSERT_EQ(p.weights.config.depth, 12);
  torch::Tensor x = Input(1, 224, 224, 12);
  torch::Tensor ref = ScriptCall(p.script, "forward", x);
  EXPECT_LT(MaxAbsDiff(p.native.Logits(x), ref), 1e-4);
  EXPECT_EQ(p.native.Features(x).sizes(), (std::vector<int64_t>{1, 384}));
}

TEST(Dinov2Test, Bf16StaysCloseToFloat) {
  VitWeights w = RandomVitWeights(VitSize::kSmall, 8, 13, /*depth=*/2);
  Dinov2 f32(w);
  Dinov2Options o;
  o.bf16 = true;
  Dinov2 bf16(w, o);
  torch::Tensor x = Input(8, 224, 224, 14);
  torch::Tensor a = f32.Logits(x), b = bf16.Logits(x);
  EXPECT_GT(MaxAbsDiff(a, b), 0);  // really ran in bf16
  // bf16 keeps 8 bits of mantissa, and how its kernels accumulate differs
  // by processor (AMX, AVX512-BF16, emulated): each crop's logits must
  // point the same way (cosine) and pick the same class.
  const torch::Tensor cos = torch::cosine_similarity(a, b, 1);
  EXPECT_GT(cos.min().item<double>(), 0.99) << cos;
  EXPECT_TRUE(torch::equal(a.argmax(1), b.argmax(1))) << a << b;
}

// int8 logits stay close to float32 and pick the same class on nearly every
// crop of a batch; they are not identical (the int8 path really ran).
TEST(Dinov2Test, Int8StaysCloseToFloatAndAgreesOnTop1) {
  VitWeights w = RandomVitWeights(VitSize::kSmall, 8, 21, /*depth=*/2);
  Dinov2 f32(w);
  Dinov2Options o;
  o.int8 = true;
  Dinov2 int8(w, o);
  torch::Tensor x = Input(16, 224, 224, 22);
  torch::Tensor a = f32.Logits(x), b = int8.Logits(x);
  ASSERT_EQ(b.sizes(), a.sizes());
  const double range = a.abs().max().item<double>();
  EXPECT_GT(MaxAbsDiff(a, b), 1e-5);  // really ran in int8
  EXPECT_LT(MaxAbsDiff(a, b), 0.05 * range);
  const int64_t agree = a.argmax(1).eq(b.argmax(1)).sum().item<int64_t>();
  EXPECT_GE(agree, 15);
  // The crops do not all share one class (agreement would then be trivial).
  EXPECT_GT(std::get<0>(at::_unique(a.argmax(1))).numel(), 1);
  // Features too (the head stays float32).
  const torch::Tensor fa = f32.Features(x), fb = int8.Features(x);
  EXPECT_LT(MaxAbsDiff(fa, fb), 0.05 * fa.abs().max().item<double>());
}

TEST(Dinov2Test, Int8RefusesBf16AndNonCpuDevices) {
  VitWeights w = RandomVitWeights(VitSize::kSmall, 8, 23, /*depth=*/1);
  Dinov2Options o;
  o.int8 = true;
  o.bf16 = true;
  EXPECT_THROW(Dinov2(w, o), Error);
  o.bf16 = false;
  o.device = torch::Device(torch::kCUDA, 0);
  EXPECT_THROW(Dinov2(w, o), Error);
}

// The lead's pipeline runs the pose model on its own thread beside the
// detector: two threads with one OpenMP thread each on one int8 model give
// the serial answers.
TEST(Dinov2Test, Int8RunsFromTwoThreadsAtOnce) {
  VitWeights w = RandomVitWeights(VitSize::kSmall, 8, 24, /*depth=*/2);
  Dinov2Options o;
  o.int8 = true;
  Dinov2 int8(w, o);
  const std::vector<torch::Tensor> xs = {Input(2, 224, 224, 25), Input(1, 224, 224, 26)};
  std::vector<torch::Tensor> want;
  for (const auto& x : xs) want.push_back(int8.Logits(x));
  std::vector<std::vector<torch::Tensor>> got(2);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      SetThreadIntraOpThreads(1);
      for (int k = 0; k < 4; ++k) got[t].push_back(int8.Logits(xs[t]));
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 2; ++t) {
    ASSERT_EQ(got[t].size(), 4u);
    for (const auto& g : got[t]) EXPECT_LT(MaxAbsDiff(g, want[t]), 1e-4);
  }
}

TEST(Dinov2Test, HeadOnlyOnFeaturesEqualsLogits) {
  Pair p(RandomVitWeights(VitSize::kSmall, 8, 15, /*depth=*/1));
  torch::Tensor x = Input(2, 224, 224, 16);
  EXPECT_LT(MaxAbsDiff(p.native.Head(p.native.Features(x)), p.native.Logits(x)), 1e-6);
  EXPECT_LT(MaxAbsDiff(p.native.Head(p.native.Features(x)),
                       ScriptCall(p.script, "head", ScriptCall(p.script, "features", x))),
            1e-4);
}

TEST(Dinov2Test, BackboneWithoutHeadGivesFeaturesOnly) {
  Dinov2 m(RandomVitWeights(VitSize::kSmall, 0, 17, /*depth=*/1));
  EXPECT_EQ(m.num_classes(), 0);
  torch::Tensor x = Input(1, 224, 224, 18);
  EXPECT_EQ(m.Features(x).size(1), 384);
  EXPECT_THROW(m.Logits(x), Error);
}

TEST(Dinov2Test, RejectsBadInputShape) {
  Dinov2 m(RandomVitWeights(VitSize::kSmall, 8, 19, /*depth=*/1));
  EXPECT_THROW(m.Logits(torch::zeros({1, 1, 224, 224})), Error);
  EXPECT_THROW(m.Logits(torch::zeros({1, 3, 10, 224})), Error);
}

// Bicubic convolution kernel with A = -0.75 (PyTorch's), align_corners false.
double Cubic(double x) {
  const double a = -0.75;
  x = std::abs(x);
  if (x <= 1) return ((a + 2) * x - (a + 3)) * x * x + 1;
  if (x < 2) return ((a * x - 5 * a) * x + 8 * a) * x - 4 * a;
  return 0;
}

TEST(Dinov2Test, PositionResamplingIsPytorchBicubicWithOffsetScale) {
  const int g = 37, d = 3, n = 16;  // 224 px -> 16 patches
  auto gen = at::detail::createCPUGenerator(20);
  torch::Tensor pos = torch::randn({1, 1 + g * g, d}, gen);
  torch::Tensor got = ResamplePosEmbed(pos, 224, 224);
  ASSERT_EQ(got.sizes(), (std::vector<int64_t>{1, 1 + n * n, d}));
  EXPECT_TRUE(got[0][0].equal(pos[0][0]));  // CLS position untouched
  // Source coordinate of output pixel i: (i + 0.5) / scale - 0.5 with
  // scale = (n + 0.1) / g (the given factor, not n / g), borders clamped.
  const double inv = g / (n + 0.1);
  auto grid = pos[0].narrow(0, 1, g * g).reshape({g, g, d});
  auto acc = grid.accessor<float, 3>();
  auto out = got[0].narrow(0, 1, n * n).reshape({n, n, d});
  double worst = 0;
  for (int oy = 0; oy < n; ++oy) {
    for (int ox = 0; ox < n; ++ox) {
      const double sy = (oy + 0.5) * inv - 0.5, sx = (ox + 0.5) * inv - 0.5;
      const int iy = static_cast<int>(std::floor(sy)), ix = static_cast<int>(std::floor(sx));
      for (int c = 0; c < d; ++c) {
        double v = 0;
        for (int ky = -1; ky <= 2; ++ky) {
          for (int kx = -1; kx <= 2; ++kx) {
            const int yy = std::clamp(iy + ky, 0, g - 1), xx = std::clamp(ix + kx, 0, g - 1);
            v += Cubic(sy - (iy + ky)) * Cubic(sx - (ix + kx)) * acc[yy][xx][c];
          }
        }
        worst = std::max(worst, std::abs(v - out[oy][ox][c].item<double>()));
      }
    }
  }
  EXPECT_LT(worst, 1e-5);
  // At the training size nothing is resampled.
  EXPECT_TRUE(ResamplePosEmbed(pos, 518, 518).equal(pos));
}

}  // namespace
}  // namespace doac
