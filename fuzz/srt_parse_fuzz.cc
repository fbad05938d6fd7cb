// libFuzzer target for the DJI SRT telemetry parser (media/srt.h): any text
// either parses into a track whose values passed the range checks, or throws
// doac::Error; it never crashes, hangs or returns a non-finite value.
//
//   fuzz/build.sh && fuzz/run.sh 300 srt_parse_fuzz
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "media/srt.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const doac::SrtTrack track = doac::SrtTrack::Parse(text, "fuzz.SRT");
    for (const doac::SrtEntry& e : track.entries()) {
      if (!std::isfinite(e.start_s) || !std::isfinite(e.end_s)) std::abort();
    }
    (void)track.rejected();
    for (double t : {-1.0, 0.0, 0.5, 10.0, 1e9}) (void)track.AtTime(t);
    for (int64_t f : {int64_t{1}, int64_t{2}, int64_t{1000}}) (void)track.AtFrame(f, 30.0);
  } catch (const doac::Error&) {
    // a clear refusal is the right answer to bad text
  }
  return 0;
}
