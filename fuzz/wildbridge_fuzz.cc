// libFuzzer target for what doac reads from a WildBridge (DJI) app: the
// telemetry stream (TCP 8081, one JSON object per line, split by
// LineSplitter with its cap), the HTTP replies of the command port (8080)
// and the discovery datagram. The first byte picks which and the chunk size.
// What must hold: no crash, hang or leak; a line over the cap is dropped, not
// kept; every value a telemetry line sets is finite and in its range; a
// complete reply never has a body longer than the bytes given.
//
//   fuzz/build.sh && fuzz/run.sh 300 wildbridge_fuzz
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "wildbridge/discovery.h"
#include "wildbridge/http.h"
#include "wildbridge/telemetry.h"

namespace {

using namespace doac::wildbridge;

void Within(const std::optional<double>& v, double lo, double hi) {
  if (v && !(std::isfinite(*v) && *v >= lo && *v <= hi)) std::abort();
}

void Telemetry(const uint8_t* data, size_t size, size_t chunk) {
  constexpr size_t kCap = 512;
  LineSplitter split(kCap);
  auto line = [](std::string_view l) {
    if (l.size() > kCap) std::abort();
    TelemetryRecord r;
    std::string err;
    if (!ParseTelemetryLine(l, &r, &err)) return;
    Within(r.lat_deg, -90, 90);
    Within(r.lon_deg, -180, 180);
    Within(r.home_lat_deg, -90, 90);
    Within(r.home_lon_deg, -180, 180);
    for (const auto* v : {&r.alt_m, &r.vn, &r.ve, &r.vd, &r.heading_deg, &r.pitch_deg, &r.roll_deg,
                          &r.yaw_deg, &r.gimbal_pitch_deg}) {
      if (*v && !std::isfinite(**v)) std::abort();
    }
    if (r.battery_pct && (*r.battery_pct < 0 || *r.battery_pct > 100)) std::abort();
    if (r.satellites && *r.satellites < 0) std::abort();
  };
  for (size_t i = 0; i < size; i += chunk) {
    split.Feed(reinterpret_cast<const char*>(data + i), std::min(chunk, size - i), line, [] {});
    if (split.buffered() > kCap + 1) std::abort();
  }
}

void Reply(const uint8_t* data, size_t size, bool at_eof) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  HttpReply r;
  std::string err;
  if (ParseHttpReply(bytes, at_eof, &r, &err) == 1 && r.body.size() > size) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t pick = data[0];
  ++data;
  --size;
  switch (pick % 3) {
    case 0:
      Telemetry(data, size, 1 + (pick >> 2));
      break;
    case 1:
      Reply(data, size, (pick & 4) != 0);
      break;
    default: {
      DiscoveryReply d;
      std::string err;
      (void)ParseDiscoveryReply(std::string(reinterpret_cast<const char*>(data), size), &d, &err);
    }
  }
  return 0;
}
