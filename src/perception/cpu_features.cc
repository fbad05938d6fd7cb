#include "perception/cpu_features.h"

#include <fstream>
#include <set>
#include <sstream>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define DOAC_X86 1
#endif

namespace doac {

std::string CpuFeatures::Summary() const {
  std::string s;
  auto add = [&](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ' ';
    s += name;
  };
  add(avx2, "avx2");
  add(avx512f, "avx512f");
  add(avx512_vnni, "avx512_vnni");
  add(avx_vnni, "avx_vnni");
  add(avx512_bf16, "avx512_bf16");
  add(amx_bf16, "amx_bf16");
  add(amx_int8, "amx_int8");
  return s;
}

CpuFeatures CpuFeaturesFromFlags(const std::string& flags) {
  std::istringstream in(flags);
  std::set<std::string> have;
  for (std::string w; in >> w;) have.insert(w);
  auto has = [&](const char* n) { return have.count(n) > 0; };
  CpuFeatures f;
  f.avx2 = has("avx2");
  f.avx512f = has("avx512f");
  f.avx512_vnni = has("avx512_vnni");
  f.avx_vnni = has("avx_vnni");
  f.avx512_bf16 = has("avx512_bf16");
  f.amx_bf16 = has("amx_bf16");
  f.amx_int8 = has("amx_int8");
  return f;
}

namespace {

CpuFeatures FromProcCpuinfo() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("flags", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return CpuFeaturesFromFlags(line.substr(colon + 1));
    }
  }
  return CpuFeatures{};
}

#ifdef DOAC_X86
unsigned long long Xcr0() {
  unsigned int eax = 0, edx = 0;
  __asm__ volatile("xgetbv" : "=a"(eax), "=d"(edx) : "c"(0));
  return (static_cast<unsigned long long>(edx) << 32) | eax;
}

CpuFeatures FromCpuid() {
  CpuFeatures f;
  unsigned int a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return FromProcCpuinfo();
  const bool osxsave = (c >> 27) & 1;
  const unsigned long long xcr0 = osxsave ? Xcr0() : 0;
  const bool os_avx = (xcr0 & 0x6) == 0x6;                 // XMM, YMM
  const bool os_avx512 = os_avx && (xcr0 & 0xe0) == 0xe0;  // opmask, ZMM_Hi256, Hi16_ZMM
  const bool os_amx = (xcr0 & 0x60000) == 0x60000;         // XTILECFG, XTILEDATA
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return f;
  f.avx2 = os_avx && ((b >> 5) & 1);
  f.avx512f = os_avx512 && ((b >> 16) & 1);
  f.avx512_vnni = os_avx512 && ((c >> 11) & 1);
  f.amx_bf16 = os_amx && ((d >> 22) & 1) && ((d >> 24) & 1);
  f.amx_int8 = os_amx && ((d >> 25) & 1) && ((d >> 24) & 1);
  const unsigned int max_sub = a;
  if (max_sub >= 1 && __get_cpuid_count(7, 1, &a, &b, &c, &d)) {
    f.avx_vnni = os_avx && ((a >> 4) & 1);
    f.avx512_bf16 = os_avx512 && ((a >> 5) & 1);
  }
  return f;
}
#endif

}  // namespace

const CpuFeatures& DetectCpuFeatures() {
#ifdef DOAC_X86
  static const CpuFeatures f = FromCpuid();
#else
  static const CpuFeatures f = FromProcCpuinfo();
#endif
  return f;
}

AutoPrecisionPick AutoPrecision(const CpuFeatures& f, bool on_cpu, bool native_pose) {
  AutoPrecisionPick p;
  if (!on_cpu) return p;
  if (native_pose) {
    if (f.amx_bf16 || f.avx512_bf16) {
      p.pose = Precision::kBf16;
    } else if (f.avx512_vnni || f.avx_vnni) {
      p.pose = Precision::kInt8;
    }
  }
  if (f.amx_bf16) p.detector = Precision::kBf16;
  return p;
}

}  // namespace doac
