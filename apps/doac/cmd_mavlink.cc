// `doac mavlink-selftest`: the doac side of the node-mavlink interop test
// (tests/mavlink_interop). --encode writes doac's sample messages as wire
// bytes plus the values they carry; --decode reads wire bytes made by
// another implementation and prints what doac decoded, one JSON per line.
#include <cstdio>
#include <string>

#include "apps/doac/command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "mavlink/messages_json.h"
#include "mavlink/wire.h"

namespace doac::app {
namespace cmd_mavlink {

void Encode(const std::string& bin_path, const std::string& json_path, bool v1) {
  std::string bytes, lines;
  uint8_t seq = 0;
  for (const auto& m : mavlink::SampleMessages()) {
    const mavlink::Frame f = mavlink::MakeFrame(m, 1, 191, seq++);
    const auto b = v1 && f.msgid < 256 ? mavlink::EncodeV1(f) : mavlink::EncodeV2(f);
    bytes.append(b.begin(), b.end());
    Json j = mavlink::MessageToJson(m);
    j["_seq"] = f.seq;
    j["_version"] = v1 && f.msgid < 256 ? 1 : 2;
    lines += j.dump() + "\n";
  }
  WriteFileAtomic(bin_path, bytes);
  WriteFileAtomic(json_path, lines);
}

void Decode(const std::string& bin_path) {
  const std::string bytes = ReadFile(bin_path);
  mavlink::Parser p;
  std::vector<mavlink::Frame> frames;
  p.Push(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), &frames);
  for (const auto& f : frames) {
    auto m = mavlink::Unpack(f);
    if (!m) continue;
    Json j = mavlink::MessageToJson(*m);
    j["_seq"] = f.seq;
    j["_version"] = f.version;
    j["_sysid"] = f.sysid;
    j["_compid"] = f.compid;
    std::printf("%s\n", j.dump().c_str());
  }
  const auto& s = p.stats();
  std::fprintf(
      stderr, "frames %llu unknown %llu bad_crc %llu bad_header %llu skipped %llu\n",
      static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.unknown),
      static_cast<unsigned long long>(s.bad_crc), static_cast<unsigned long long>(s.bad_header),
      static_cast<unsigned long long>(s.skipped_bytes));
}

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand("mavlink-selftest",
                                 "Encode or decode MAVLink sample frames (interop testing)");
  auto encode = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  auto decode = std::make_shared<std::string>();
  auto v1 = std::make_shared<bool>(false);
  auto table = std::make_shared<bool>(false);
  sub->add_flag("--table", *table, "print id, name, CRC_EXTRA, min and max payload length");
  sub->add_option("--encode", *encode, "write doac's sample frames to this file");
  sub->add_option("--json", *json, "with --encode: write the encoded values here (JSON Lines)");
  sub->add_flag("--v1", *v1, "with --encode: use MAVLink v1 framing where the id allows");
  sub->add_option("--decode", *decode, "decode this file of frames, print JSON Lines");
  sub->callback([=] {
    if (*table) {
      for (const auto& m : mavlink::KnownMessages()) {
        std::printf("%u %s %u %u %u\n", m.id, m.name, m.crc_extra, m.min_len, m.max_len);
      }
      return;
    }
    if (encode->empty() == decode->empty())
      throw Error("mavlink-selftest: give --encode or --decode");
    if (!encode->empty()) {
      if (json->empty()) throw Error("--json: required with --encode");
      Encode(*encode, *json, *v1);
    } else {
      Decode(*decode);
    }
  });
}

}  // namespace cmd_mavlink
DOAC_COMMAND(mavlink_selftest, cmd_mavlink::Setup);
}  // namespace doac::app
