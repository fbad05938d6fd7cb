// libFuzzer target for the operator view's request-head parser
// (ui/http_head.h), fed as the gate feeds it: the bytes arrive in chunks
// whose sizes come from the input, and the parse is retried after each. A
// complete head never claims more bytes than it was given, and parsing the
// same bytes at once gives the same answer.
//
//   fuzz/build.sh && fuzz/run.sh 300 http_head_fuzz
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ui/http_head.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace doac::ui;
  if (size == 0) return 0;
  const size_t chunk = 1 + (data[0] & 63);
  const size_t max_bytes = 64 + (data[0] >> 6) * 512;
  std::string buffered;
  HeadStatus status = HeadStatus::kIncomplete;
  HttpHead head;
  size_t head_bytes = 0;
  for (size_t i = 1; i < size && status == HeadStatus::kIncomplete; i += chunk) {
    buffered.append(reinterpret_cast<const char*>(data + i), std::min(chunk, size - i));
    status = ParseHttpHead(buffered, max_bytes, &head, &head_bytes);
  }
  if (status == HeadStatus::kComplete) {
    if (head_bytes == 0 || head_bytes > buffered.size() || head_bytes > max_bytes) std::abort();
    (void)head.Field("X-Doac-Token");
    (void)head.QueryParam("token");
    (void)head.WantsClose();
    HttpHead again;
    size_t again_bytes = 0;
    if (ParseHttpHead(buffered, max_bytes, &again, &again_bytes) != HeadStatus::kComplete ||
        again_bytes != head_bytes || again.path != head.path) {
      std::abort();
    }
  }
  return 0;
}
