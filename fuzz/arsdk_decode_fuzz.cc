// libFuzzer target for doac's ARSDK codec and link: arbitrary bytes, cut into
// datagrams whose sizes come from the input itself, must never crash, hang or
// read out of bounds; every command that decodes must re-encode to exactly
// the bytes it came from; and both ends of a link fed the same datagrams
// must only ever send frames that split cleanly again.
//
//   fuzz/build.sh && fuzz/run.sh 300 arsdk_decode_fuzz    (see docs/flight.md)
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "arsdk/endpoint.h"
#include "arsdk/messages.h"
#include "arsdk/wire.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace doac::arsdk;
  if (size == 0) return 0;
  // The first byte picks the datagram size (1..256), so packed frames are covered.
  const size_t chunk = 1 + data[0];
  std::vector<std::vector<uint8_t>> sent;
  auto keep = [&sent](const std::vector<uint8_t>& d) { sent.push_back(d); };
  EndpointConfig cfg;
  cfg.max_queue = 4;
  Endpoint controller(Role::kController, cfg, keep);
  Endpoint drone(Role::kDrone, cfg, keep);
  double now = 0;
  for (size_t i = 1; i < size; i += chunk) {
    const size_t n = i + chunk <= size ? chunk : size - i;
    SplitStats st;
    for (const Frame& f : SplitDatagram(data + i, n, &st)) {
      Message m;
      if (DecodeCommand(f.payload, &m) == DecodeStatus::kOk && EncodeCommand(m) != f.payload) {
        std::abort();
      }
    }
    now += 0.05;
    for (const Message& m : controller.Receive(data + i, n, now)) drone.Send(m, now);
    drone.Receive(data + i, n, now);
    controller.Tick(now);
    drone.Tick(now);
  }
  for (const auto& d : sent) {
    SplitStats st;
    const auto frames = SplitDatagram(d.data(), d.size(), &st);
    if (frames.size() != 1 || st.bad_frames != 0) std::abort();
  }
  return 0;
}
