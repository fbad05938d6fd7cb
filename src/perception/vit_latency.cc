#include "perception/vit_latency.h"

#include <ATen/Parallel.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>

#include "perception/dinov2.h"
#include "perception/runtime.h"
#include "perception/vit_script.h"

namespace doac {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double CpuMs() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return (r.ru_utime.tv_sec + r.ru_stime.tv_sec) * 1e3 +
         (r.ru_utime.tv_usec + r.ru_stime.tv_usec) / 1e3;
}

VitWeights BenchWeights() { return RandomVitWeights(VitSize::kSmall, 8, 2024); }

double MaxAbs(const torch::Tensor& t) { return t.abs().max().item<double>(); }

}  // namespace

std::vector<VitLatency> MeasureVitLatency(const std::vector<int>& batches, int rounds,
                                          int input_size) {
  VitWeights w = BenchWeights();
  torch::jit::Module script = PrepareForInference(BuildVitClassifierScript(w), RuntimeOptions{});
  Dinov2 native(w);
  Dinov2Options o;
  o.bf16 = true;
  Dinov2 native_bf16(w, o);
  o.bf16 = false;
  o.int8 = true;
  Dinov2 native_int8(w, o);
  o.int8 = false;
  o.cpu_threads = 0;
  Dinov2 native_aten(w, o);
  const int process_threads = at::get_num_threads();
  torch::NoGradGuard no_grad;

  struct Variant {
    std::string name;
    std::function<void(const torch::Tensor&)> run;
  };
  const std::vector<Variant> variants = {
      {"native", [&](const torch::Tensor& x) { native.Logits(x); }},
      {"native-bf16", [&](const torch::Tensor& x) { native_bf16.Logits(x); }},
      {"native-int8", [&](const torch::Tensor& x) { native_int8.Logits(x); }},
      {"native-aten", [&](const torch::Tensor& x) { native_aten.Logits(x); }},
      {"torchscript", [&](const torch::Tensor& x) { script.forward({x}); }},
      {"torchscript-1t",
       [&](const torch::Tensor& x) {
         at::set_num_threads(1);
         script.forward({x});
         at::set_num_threads(process_threads);
       }},
  };
  std::vector<VitLatency> out;
  std::vector<torch::Tensor> inputs;
  for (int b : batches) {
    VitLatency r;
    r.batch = b;
    r.input_size = input_size;
    inputs.push_back(torch::randn({b, 3, input_size, input_size}));
    torch::Tensor ref = script.forward({inputs.back()}).toTensor();
    r.logit_range = MaxAbs(ref);
    r.max_abs_diff = MaxAbs(native.Logits(inputs.back()) - ref);
    r.max_abs_diff_bf16 = MaxAbs(native_bf16.Logits(inputs.back()) - ref);
    r.max_abs_diff_int8 = MaxAbs(native_int8.Logits(inputs.back()) - ref);
    out.push_back(r);
  }
  // Warm-up: TorchScript's profiling executor optimises after its first runs.
  for (int k = 0; k < 2; ++k) {
    for (const torch::Tensor& x : inputs) {
      for (const Variant& v : variants) v.run(x);
    }
  }
  // [batch][variant] -> samples
  std::vector<std::vector<std::vector<double>>> wall(
      out.size(), std::vector<std::vector<double>>(variants.size())),
      cpu = wall;
  for (int round = 0; round < rounds; ++round) {
    for (size_t i = 0; i < out.size(); ++i) {
      for (size_t v = 0; v < variants.size(); ++v) {
        const double c0 = CpuMs();
        const auto t0 = std::chrono::steady_clock::now();
        variants[v].run(inputs[i]);
        wall[i][v].push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        cpu[i][v].push_back(CpuMs() - c0);
      }
    }
  }
  for (size_t i = 0; i < out.size(); ++i) {
    for (size_t v = 0; v < variants.size(); ++v) {
      out[i].timings.push_back({variants[v].name, Median(wall[i][v]), Median(cpu[i][v])});
    }
  }
  return out;
}

std::string FormatVitLatency(const std::vector<VitLatency>& results) {
  std::string s;
  char buf[200];
  for (const VitLatency& r : results) {
    std::snprintf(buf, sizeof(buf),
                  "vit-s/14 %dpx batch %d (ms per batch, wall/cpu):", r.input_size, r.batch);
    s += buf;
    for (const VitTiming& t : r.timings) {
      std::snprintf(buf, sizeof(buf), " %s %.1f/%.1f", t.variant.c_str(), t.wall_ms, t.cpu_ms);
      s += buf;
    }
    std::snprintf(buf, sizeof(buf),
                  "; max |diff| f32 %.1e, bf16 %.1e, int8 %.1e (|logit| <= %.1f)\n", r.max_abs_diff,
                  r.max_abs_diff_bf16, r.max_abs_diff_int8, r.logit_range);
    s += buf;
  }
  return s;
}

struct VitBenchModel::Impl {
  std::unique_ptr<Dinov2> native;
  torch::jit::Module script;
  torch::Tensor x;
};

VitBenchModel::VitBenchModel(Kind kind, int batch) : impl_(std::make_unique<Impl>()) {
  VitWeights w = BenchWeights();
  if (kind == kTorchScript) {
    impl_->script = PrepareForInference(BuildVitClassifierScript(w), RuntimeOptions{});
  } else {
    Dinov2Options o;
    o.bf16 = kind == kNativeBf16;
    o.int8 = kind == kNativeInt8;
    impl_->native = std::make_unique<Dinov2>(w, o);
  }
  impl_->x = torch::randn({batch, 3, 224, 224});
  Run();  // warm-up
}

VitBenchModel::~VitBenchModel() = default;

void VitBenchModel::Run() {
  torch::NoGradGuard no_grad;
  if (impl_->native) {
    impl_->native->Logits(impl_->x);
  } else {
    impl_->script.forward({impl_->x});
  }
}

}  // namespace doac
