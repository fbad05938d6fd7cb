// `doac arsdk-selftest`: the doac side of the node-bebop interop test
// (tests/arsdk_interop). --encode writes doac's sample messages as ARSDK
// frames, each on the buffer its sender uses, plus a ping, and the values
// they carry (JSON Lines, with each frame's offset and size); --decode reads
// frames made by another implementation and prints what doac decoded.
#include <cstdio>
#include <string>

#include "apps/doac/command.h"
#include "arsdk/endpoint.h"
#include "arsdk/messages_json.h"
#include "arsdk/wire.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace doac::app {
namespace cmd_arsdk {
namespace as = arsdk;

bool AckedBuffer(uint8_t b) {
  return b == as::kBufferC2dAck || b == as::kBufferC2dEmergency || b == as::kBufferD2cEvent;
}

void Encode(const std::string& bin_path, const std::string& json_path) {
  std::vector<uint8_t> bytes;
  std::string lines;
  uint8_t seq[256] = {};
  auto add = [&](as::Frame f, Json j) {
    f.seq = seq[f.buffer]++;
    j["_offset"] = bytes.size();
    j["_size"] = as::kHeaderSize + f.payload.size();
    j["_buffer"] = f.buffer;
    j["_type"] = f.type;
    j["_seq"] = f.seq;
    as::AppendFrame(f, &bytes);
    lines += j.dump() + "\n";
  };
  for (const as::Message& m : as::SampleMessages()) {
    as::Frame f;
    f.buffer = as::MessageBuffer(m);
    f.type = AckedBuffer(f.buffer) ? as::kFrameDataWithAck : as::kFrameData;
    f.payload = as::EncodeCommand(m);
    add(f, as::MessageToJson(m));
  }
  as::Frame ping;
  ping.buffer = as::kBufferPing;
  ping.payload = {0x39, 0x30, 0, 0, 0x40, 0x42, 0x0f, 0};  // 12345 s, 1000000 ns
  add(ping, Json{{"msg", "ping"}, {"seconds", 12345}, {"nanoseconds", 1000000}});
  WriteFileAtomic(bin_path, std::string(bytes.begin(), bytes.end()));
  WriteFileAtomic(json_path, lines);
}

void Decode(const std::string& bin_path) {
  const std::string raw = ReadFile(bin_path);
  as::SplitStats st;
  const auto frames =
      as::SplitDatagram(reinterpret_cast<const uint8_t*>(raw.data()), raw.size(), &st);
  uint64_t unknown = 0, malformed = 0;
  for (const as::Frame& f : frames) {
    Json j;
    if (f.type == as::kFrameAck) {
      j = {{"msg", "ack"}, {"for_buffer", f.buffer - as::kAckBufferOffset}};
      if (f.payload.size() == 1) j["acked_seq"] = f.payload[0];
    } else if (f.buffer == as::kBufferPing || f.buffer == as::kBufferPong) {
      j = {{"msg", f.buffer == as::kBufferPing ? "ping" : "pong"}, {"payload", f.payload}};
    } else {
      as::Message m;
      const as::DecodeStatus s = as::DecodeCommand(f.payload, &m);
      if (s == as::DecodeStatus::kOk) {
        j = as::MessageToJson(m);
      } else {
        (s == as::DecodeStatus::kUnknown ? unknown : malformed)++;
        continue;
      }
    }
    j["_buffer"] = f.buffer;
    j["_type"] = f.type;
    j["_seq"] = f.seq;
    std::printf("%s\n", j.dump().c_str());
  }
  std::fprintf(
      stderr, "frames %llu bad %llu unknown %llu malformed %llu\n",
      static_cast<unsigned long long>(st.frames), static_cast<unsigned long long>(st.bad_frames),
      static_cast<unsigned long long>(unknown), static_cast<unsigned long long>(malformed));
}

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand("arsdk-selftest",
                                 "Encode or decode ARSDK sample frames (interop testing)");
  auto encode = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  auto decode = std::make_shared<std::string>();
  auto table = std::make_shared<bool>(false);
  sub->add_flag("--table", *table, "print project, class, id, buffer and name of every message");
  sub->add_option("--encode", *encode, "write doac's sample frames to this file");
  sub->add_option("--json", *json, "with --encode: write the encoded values here (JSON Lines)");
  sub->add_option("--decode", *decode, "decode this file of frames, print JSON Lines");
  sub->callback([=] {
    if (*table) {
      for (const auto& m : as::KnownMessages()) {
        std::printf("%u %u %u %u %s\n", m.key.project, m.key.cls, m.key.id, m.buffer, m.name);
      }
      return;
    }
    if (encode->empty() == decode->empty()) {
      throw Error("arsdk-selftest: give --encode or --decode");
    }
    if (!encode->empty()) {
      if (json->empty()) throw Error("--json: required with --encode");
      Encode(*encode, *json);
    } else {
      Decode(*decode);
    }
  });
}

}  // namespace cmd_arsdk
DOAC_COMMAND(arsdk_selftest, cmd_arsdk::Setup);
}  // namespace doac::app
