// libFuzzer target for the configuration reader: YAML (or JSON) text through
// yaml-cpp into JSON (core/config.h), then through the schema's checks
// (core/config_schema.h) as a --config layer. Every input is either accepted
// or refused with doac::Error; nothing crashes, recurses without bound or
// explodes (aliases).
//
//   fuzz/build.sh && fuzz/run.sh 300 config_fuzz
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/config.h"
#include "core/config_schema.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const doac::Json layer = doac::ParseConfigText(text, "fuzz.yaml");
    doac::CheckConfigLayer(layer, "fuzz.yaml");
    // Merging over the defaults costs four parses (a copy of every key):
    // the relations are checked for one accepted layer in eight.
    if (size > 0 && (data[size - 1] & 7) == 0) {
      static const doac::Json defaults = doac::DefaultConfig();
      doac::Json merged = defaults;
      doac::MergeConfig(&merged, layer);
      doac::CheckConfigRelations(merged);
    }
  } catch (const doac::Error&) {
    // a clear refusal is the right answer to a bad config
  }
  return 0;
}
