// The processor features that decide which precision `--precision auto`
// picks (docs/models.md, "Precision"), read with cpuid (x86) or from
// /proc/cpuinfo's flags. Torch-free.
#ifndef DOAC_PERCEPTION_CPU_FEATURES_H_
#define DOAC_PERCEPTION_CPU_FEATURES_H_

#include <string>

#include "core/precision.h"

namespace doac {

struct CpuFeatures {
  bool avx2 = false;
  bool avx512f = false;
  bool avx512_vnni = false;  // int8 dot products on 512-bit vectors
  bool avx_vnni = false;     // the same on 256-bit vectors (Alder Lake and later)
  bool avx512_bf16 = false;  // bf16 dot products (Cooper Lake, Zen 4 and later)
  bool amx_bf16 = false;     // AMX tiles with bf16 (Sapphire Rapids and later)
  bool amx_int8 = false;
  // The features present, space separated in the order above ("" for none).
  std::string Summary() const;
};

// This processor's features: cpuid on x86 (each vector extension only when
// the operating system saves its registers, XCR0), else /proc/cpuinfo.
// Computed once.
const CpuFeatures& DetectCpuFeatures();

// Features from a /proc/cpuinfo "flags" line (or any space separated list
// of Linux flag names: avx2 avx512f avx512_vnni avx_vnni avx512_bf16 amx_bf16
// amx_int8).
CpuFeatures CpuFeaturesFromFlags(const std::string& flags);

// What `--precision auto` runs on a processor with `f`, before the
// agreement check:
//   pose: bf16 with AMX-BF16 or AVX512-BF16; else int8 with AVX512-VNNI or
//         AVX-VNNI; else fp32. Only the native DINOv2 .pth path has bf16 and
//         int8: a TorchScript pose model stays fp32.
//   detector: bf16 with AMX-BF16; else fp32 (its bf16 path is not measured
//         on AVX512-BF16 without AMX, docs/models.md).
//   Off the CPU (--device cuda) both stay fp32.
struct AutoPrecisionPick {
  Precision pose = Precision::kFp32;
  Precision detector = Precision::kFp32;
};
AutoPrecisionPick AutoPrecision(const CpuFeatures& f, bool on_cpu, bool native_pose);

}  // namespace doac

#endif  // DOAC_PERCEPTION_CPU_FEATURES_H_
