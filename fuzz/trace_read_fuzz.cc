// libFuzzer target for the trace reader (media/trace.h): any file either reads
// as frames whose values passed the checks at entry, or throws doac::Error
// naming the file and line; it never crashes or hangs. The input is served
// from memory (memfd) under /proc/self/fd, so no disk is touched.
//
//   fuzz/build.sh && fuzz/run.sh 300 trace_read_fuzz
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "media/trace.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const int fd = memfd_create("trace", 0);
  if (fd < 0) return 0;
  size_t off = 0;
  while (off < size) {
    const ssize_t n = write(fd, data + off, size - off);
    if (n <= 0) break;
    off += static_cast<size_t>(n);
  }
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  try {
    doac::TraceReader reader(path, [](const std::string&) {});
    doac::TraceFrame f;
    int64_t last = 0;
    while (reader.Next(&f)) {
      if (f.frame <= last || !std::isfinite(f.t)) std::abort();
      last = f.frame;
      for (const doac::Detection& d : f.detections) {
        if (!std::isfinite(d.conf) || d.conf < 0 || d.conf > 1) std::abort();
      }
    }
  } catch (const doac::Error&) {
    // a clear refusal is the right answer to a bad trace
  }
  close(fd);
  return 0;
}
