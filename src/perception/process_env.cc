#include "perception/process_env.h"

#include <malloc.h>
#include <unistd.h>

#include <cstring>

namespace doac {

bool RunsModels(int argc, char** argv) {
  static const char* const kModelCommands[] = {"bench", "trace",     "replay",    "batch",
                                               "fly",   "eval-pose", "train-pose"};
  if (argc < 2 || argv == nullptr || argv[1] == nullptr) return false;
  for (const char* c : kModelCommands) {
    if (std::strcmp(argv[1], c) == 0) return true;
  }
  return false;
}

bool EnvHas(char** envp, const char* name) {
  if (envp == nullptr) return false;
  const size_t n = std::strlen(name);
  for (char** e = envp; *e != nullptr; ++e) {
    if (std::strncmp(*e, name, n) == 0 && (*e)[n] == '=') return true;
  }
  return false;
}

void SetModelProcessEnvironment(int argc, char** argv, char** envp) {
  if (!RunsModels(argc, argv)) return;
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
  if (envp == nullptr || EnvHas(envp, "OMP_WAIT_POLICY") || EnvHas(envp, "GOMP_SPINCOUNT")) return;
  static char spin[32] = "GOMP_SPINCOUNT=";
  std::strncat(spin, kOmpSpinCount, sizeof spin - std::strlen(spin) - 1);
  size_t n = 0;
  while (envp[n] != nullptr) ++n;
  if (n > 100000) return;  // an environment this large is not worth copying onto the stack
  char** env = static_cast<char**>(__builtin_alloca((n + 2) * sizeof(char*)));
  std::memcpy(env, envp, n * sizeof(char*));
  env[n] = spin;
  env[n + 1] = nullptr;
  execve("/proc/self/exe", argv, env);  // returns only on failure: carry on as we are
}

}  // namespace doac
