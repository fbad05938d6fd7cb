// What a process that runs models sets before its libraries start.
//
// libgomp reads GOMP_SPINCOUNT once, in its own initialiser, which runs
// before main(). doac's executable calls SetModelProcessEnvironment from its
// .preinit_array, which the dynamic loader runs before any shared library's
// initialiser (libtorch's registration of its operators among them, about
// 0.5 s). There, for the commands that run models:
//
//   - malloc keeps freed memory for reuse (mmap threshold 256 MiB, trim
//     threshold 1 GiB, top pad 64 MiB) instead of handing every large block
//     (a 4K frame, a weight tensor) back to the kernel and faulting it in
//     again: loading a detector and a pose ViT 4.2 -> 2.5 s, `doac trace`'s
//     system time halved (docs/models.md). Memory stays at its peak instead
//     of shrinking after it.
//   - GOMP_SPINCOUNT=kOmpSpinCount when neither it nor OMP_WAIT_POLICY is
//     set: idle OpenMP threads spin 10,000 times instead of 300,000 before
//     they sleep (as fast on a quiet machine, 2-3x faster on a busy one;
//     docs/models.md). The C library resets the environment after this
//     point, so the process executes itself again with the variable added;
//     done here, before libtorch starts, that costs milliseconds, not the
//     half second a re-execution from main() cost. A user's own setting
//     always wins.
//
// Everything here is plain C (no allocation, no C++ objects): it runs
// before the C library and C++ static objects are initialised.
#ifndef DOAC_PERCEPTION_PROCESS_ENV_H_
#define DOAC_PERCEPTION_PROCESS_ENV_H_

namespace doac {

constexpr const char* kOmpSpinCount = "10000";

// True when the command named by argv[1] runs models (bench, trace, replay,
// batch, fly, eval-pose, train-pose).
bool RunsModels(int argc, char** argv);

// True when `envp` (NAME=value entries, null-terminated) sets `name`.
bool EnvHas(char** envp, const char* name);

// The settings above. Returns only when no re-execution was needed (or it
// failed, in which case the process carries on with libgomp's default).
void SetModelProcessEnvironment(int argc, char** argv, char** envp);

}  // namespace doac

#endif  // DOAC_PERCEPTION_PROCESS_ENV_H_
