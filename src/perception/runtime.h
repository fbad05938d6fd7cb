// Where and how models run: device, threads, and how a TorchScript module is
// prepared for inference (freeze, optimise, warm up). Internal to
// src/perception and src/train (pulls in torch).
#ifndef DOAC_PERCEPTION_RUNTIME_H_
#define DOAC_PERCEPTION_RUNTIME_H_

#include <torch/script.h>

#include <string>
#include <unordered_map>

namespace doac {

struct RuntimeOptions {
  std::string device = "cpu";  // "cpu", "cuda" or "cuda:N"
  int threads = 0;             // intra-op threads; 0 = library default
  bool freeze = true;          // torch::jit::freeze (folds weights into the graph)
  bool optimize = false;       // torch::jit::optimize_for_inference after freezing
  int warmup = 2;              // forward passes run once at load time
  bool pose_bf16 = false;      // pose ViT GEMMs in bfloat16 (native .pth only)
  bool pose_int8 = false;      // pose ViT block linears in dynamic int8 (native .pth only)
  // DOAC_NATIVE_BF16=1 also turns pose_bf16 on (false: the caller resolved
  // the precision itself, as the perceiver does for --precision).
  bool pose_bf16_from_env = true;
  bool detector_bf16 = false;  // detector module and input in bfloat16
};

// Parses RuntimeOptions::device. Throws doac::Error for a malformed name or
// "cuda" when this libtorch has no CUDA device.
torch::Device ParseDevice(const std::string& device);

// Applies the thread setting once per process (later different values are
// ignored with a warning: ATen's pool can be sized only once). `threads` 0
// means one per core this process may run on (ATen's own default counts
// physical cores through cpuinfo and reads 1 on some virtual machines), unless
// the user set OMP_NUM_THREADS, which then wins.
void ApplyThreads(int threads);

// The cores this process may run on (its CPU affinity mask), at least 1.
int AvailableCores();

// Which BLAS this process loaded, e.g. "OpenBLAS 0.3.21 ... (OpenMP)", and
// whether its GEMMs run on ATen's OpenMP threads (OpenBLAS built with
// OpenMP, or single-threaded) rather than on worker threads of its own.
struct BlasInfo {
  std::string name;              // "unknown" when not OpenBLAS
  bool shares_omp_pool = false;  // no threads of its own beside OpenMP's
};
BlasInfo LoadedBlas();

// True when `path` is a TorchScript archive (zip with a code/ or
// constants.pkl entry), false for any other file. Throws doac::Error when the
// file can't be read.
bool IsTorchScriptFile(const std::string& path);

// Loads a TorchScript file onto the device, in eval mode, and reads the named
// extra files into `extra_files` (entries not present come back empty).
// Throws doac::Error "<path>: ..." for a missing or non-TorchScript file.
torch::jit::Module LoadScriptModule(const std::string& path, const RuntimeOptions& rt,
                                    std::unordered_map<std::string, std::string>* extra_files);

// Freezes / optimises per `rt`. Returns the module to run.
torch::jit::Module PrepareForInference(torch::jit::Module m, const RuntimeOptions& rt);

}  // namespace doac

#endif  // DOAC_PERCEPTION_RUNTIME_H_
