#include "perception/runtime.h"

#include <ATen/Parallel.h>
#include <dlfcn.h>
#include <sched.h>
#include <torch/cuda.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <vector>

#include "core/error.h"

namespace doac {
namespace {

// The first line of a c10::Error (the rest is a C++ stack trace).
std::string FirstLine(const std::string& s) {
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

uint32_t Le32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return u[0] | (u[1] << 8) | (u[2] << 16) | (static_cast<uint32_t>(u[3]) << 24);
}
uint16_t Le16(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return static_cast<uint16_t>(u[0] | (u[1] << 8));
}

bool IsScriptEntry(const std::string& name) {
  const auto slash = name.find('/');
  if (slash == std::string::npos) return false;
  const std::string rest = name.substr(slash + 1);
  return rest == "constants.pkl" || rest.rfind("code/", 0) == 0;
}

}  // namespace

torch::Device ParseDevice(const std::string& device) {
  if (device.empty() || device == "cpu") return torch::Device(torch::kCPU);
  if (device.rfind("cuda", 0) == 0) {
    if (!torch::cuda::is_available())
      throw Error("--device " + device + ": this libtorch build has no CUDA device");
    int index = 0;
    if (device.size() > 4) {
      if (device[4] != ':') throw Error("--device " + device + ": expected cpu, cuda or cuda:N");
      try {
        index = std::stoi(device.substr(5));
      } catch (const std::exception&) {
        throw Error("--device " + device + ": expected cpu, cuda or cuda:N");
      }
      if (index < 0 || index >= static_cast<int>(torch::cuda::device_count()))
        throw Error("--device " + device + ": no such CUDA device");
    }
    return torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(index));
  }
  throw Error("--device " + device + ": expected cpu, cuda or cuda:N");
}

int AvailableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return 1;
  return std::max(1, CPU_COUNT(&set));
}

BlasInfo LoadedBlas() {
  // OpenBLAS's own introspection, looked up at run time so that doac does not
  // link OpenBLAS itself (libtorch does). openblas_get_parallel: 0 serial,
  // 1 pthreads, 2 OpenMP.
  using GetConfig = char* (*)();
  using GetParallel = int (*)();
  auto config = reinterpret_cast<GetConfig>(dlsym(RTLD_DEFAULT, "openblas_get_config"));
  auto parallel = reinterpret_cast<GetParallel>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
  BlasInfo b;
  if (config == nullptr || parallel == nullptr) {
    b.name = "unknown";
    return b;
  }
  const int mode = parallel();
  b.name = std::string("OpenBLAS ") + config() +
           (mode == 2   ? " (OpenMP)"
            : mode == 1 ? " (pthreads)"
                        : " (serial)");
  b.shares_omp_pool = mode != 1;
  return b;
}

void ApplyThreads(int threads) {
  static std::mutex mu;
  static int applied = 0;
  std::lock_guard<std::mutex> lock(mu);
  if (threads <= 0) {
    if (applied != 0 || std::getenv("OMP_NUM_THREADS") != nullptr) return;
    threads = AvailableCores();
  }
  if (threads == applied) return;
  if (applied != 0) {
    std::fprintf(stderr, "doac: warning: threads already set to %d, ignoring %d\n", applied,
                 threads);
    return;
  }
  at::set_num_threads(threads);
  applied = threads;
}

bool IsTorchScriptFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw Error(path + ": cannot open model file");
  const std::streamoff size = f.tellg();
  if (size < 22) return false;
  char magic[4];
  f.seekg(0);
  f.read(magic, 4);
  if (Le32(magic) != 0x04034b50) return false;  // not a zip archive
  // End of central directory: within the last 64 KiB + 22 bytes.
  const std::streamoff tail = std::min<std::streamoff>(size, 65557);
  std::vector<char> buf(static_cast<size_t>(tail));
  f.seekg(size - tail);
  f.read(buf.data(), tail);
  for (std::streamoff i = tail - 22; i >= 0; --i) {
    if (Le32(&buf[i]) != 0x06054b50) continue;
    const uint32_t cd_size = Le32(&buf[i + 12]);
    const uint32_t cd_off = Le32(&buf[i + 16]);
    if (cd_off == 0xFFFFFFFFu || static_cast<std::streamoff>(cd_off) + cd_size > size) break;
    std::vector<char> cd(cd_size);
    f.seekg(cd_off);
    f.read(cd.data(), cd_size);
    for (size_t p = 0; p + 46 <= cd.size();) {
      if (Le32(&cd[p]) != 0x02014b50) break;
      const uint16_t n = Le16(&cd[p + 28]), extra = Le16(&cd[p + 30]), comment = Le16(&cd[p + 32]);
      if (p + 46 + n > cd.size()) break;
      if (IsScriptEntry(std::string(&cd[p + 46], n))) return true;
      p += 46 + n + extra + comment;
    }
    return false;
  }
  // Zip64 or unusual layout: fall back to looking for the entry names.
  f.seekg(0);
  std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return all.find("/constants.pkl") != std::string::npos;
}

torch::jit::Module LoadScriptModule(const std::string& path, const RuntimeOptions& rt,
                                    std::unordered_map<std::string, std::string>* extra_files) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw Error(path + ": cannot open model file");
  }
  if (!IsTorchScriptFile(path)) throw Error(path + ": not a TorchScript file (no constants.pkl)");
  const torch::Device device = ParseDevice(rt.device);
  torch::jit::ExtraFilesMap extra;
  if (extra_files)
    for (const auto& kv : *extra_files) extra[kv.first] = "";
  torch::jit::Module m;
  try {
    m = torch::jit::load(path, device, extra);
  } catch (const c10::Error& e) {
    throw Error(path + ": cannot load TorchScript: " + FirstLine(e.what_without_backtrace()));
  } catch (const std::exception& e) {
    throw Error(path + ": cannot load TorchScript: " + FirstLine(e.what()));
  }
  if (extra_files)
    for (auto& kv : *extra_files) kv.second = extra[kv.first];
  m.eval();
  if (!m.find_method("forward")) throw Error(path + ": TorchScript module has no forward()");
  return m;
}

torch::jit::Module PrepareForInference(torch::jit::Module m, const RuntimeOptions& rt) {
  m.eval();
  if (rt.freeze) {
    m = torch::jit::freeze(m);
    if (rt.optimize) torch::jit::optimize_for_inference(m);
  }
  return m;
}

}  // namespace doac
