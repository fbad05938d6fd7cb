// Native DINOv2 vs TorchScript latency on this machine, for `doac bench` and
// bench/vit_bench.cc. Torch-free header: callable from the CLI.
#ifndef DOAC_PERCEPTION_VIT_LATENCY_H_
#define DOAC_PERCEPTION_VIT_LATENCY_H_

#include <memory>
#include <string>
#include <vector>

namespace doac {

// Median time of one forward of the whole batch.
struct VitTiming {
  std::string variant;  // see MeasureVitLatency
  double wall_ms = 0;
  double cpu_ms = 0;  // process CPU time (all threads, spinning included)
};

struct VitLatency {
  int batch = 1;
  int input_size = 224;
  std::vector<VitTiming> timings;
  double max_abs_diff = 0;       // native float32 vs TorchScript logits
  double max_abs_diff_bf16 = 0;  // native bf16 vs TorchScript logits
  double max_abs_diff_int8 = 0;  // native int8 vs TorchScript logits
  double logit_range = 0;        // max |logit| of the TorchScript output
};

// Builds one random ViT-S/14 + paper head (LayerNorm -> 256 -> 128 -> 8), its
// TorchScript twin (frozen, as the TorchScript pose backend runs it) and the
// native model, then times them interleaved: every round runs each variant
// once per batch size; medians over `rounds`. Variants:
//   native        float32, ATen at 1 thread during the forward (the default)
//   native-bf16   bf16 GEMMs
//   native-int8   dynamic int8 block linears (Dinov2Options::int8)
//   native-aten   float32, ATen left at the process's thread count
//   torchscript   frozen TorchScript, the process's thread count
//   torchscript-1t  the same with ATen at 1 thread
std::vector<VitLatency> MeasureVitLatency(const std::vector<int>& batches, int rounds,
                                          int input_size = 224);

// One line per batch size with every variant's wall and CPU medians.
std::string FormatVitLatency(const std::vector<VitLatency>& results);

// One variant on one fixed input, for per-iteration benchmarks (pimpl).
class VitBenchModel {
 public:
  enum Kind { kNative, kNativeBf16, kNativeInt8, kTorchScript };
  // The random ViT-S/14 + head of MeasureVitLatency, batch x 3 x 224 x 224.
  VitBenchModel(Kind kind, int batch);
  ~VitBenchModel();
  // One forward of the batch.
  void Run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace doac

#endif  // DOAC_PERCEPTION_VIT_LATENCY_H_
