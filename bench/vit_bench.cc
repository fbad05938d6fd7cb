// Native DINOv2 ViT-S/14 vs its TorchScript twin, same random weights, 224 px.
//   vit_bench                      Google Benchmark, one variant after another
//   vit_bench --interleaved [N]    N interleaved rounds, medians (the numbers
//                                  quoted in notes/issue-6.md and, with
//                                  native-int8, notes/issue-15-int8.md)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "perception/vit_latency.h"

namespace doac {
namespace {

void BM_Vit(benchmark::State& state, VitBenchModel::Kind kind) {
  const int batch = static_cast<int>(state.range(0));
  VitBenchModel m(kind, batch);
  for (auto _ : state) m.Run();
  state.counters["crops_per_s"] =
      benchmark::Counter(static_cast<double>(batch), benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK_CAPTURE(BM_Vit, native_f32, VitBenchModel::kNative)
    ->Arg(1)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Vit, native_bf16, VitBenchModel::kNativeBf16)
    ->Arg(1)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Vit, native_int8, VitBenchModel::kNativeInt8)
    ->Arg(1)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Vit, torchscript, VitBenchModel::kTorchScript)
    ->Arg(1)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace doac

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "--interleaved") == 0) {
    const int rounds = argc >= 3 ? std::stoi(argv[2]) : 7;
    std::fputs(doac::FormatVitLatency(doac::MeasureVitLatency({1, 4}, rounds)).c_str(), stdout);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
