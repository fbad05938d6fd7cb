#include "arsdk/messages.h"

#include <utility>

namespace doac::arsdk {
namespace {

template <class M>
std::vector<uint8_t> EncodeOne(const M& m) {
  ArgWriter w(M::kKey);
  M::Fields(m, [&w](const char*, const auto& v) { w.Put(v); });
  return w.bytes();
}

template <class M>
DecodeStatus DecodeOne(const std::vector<uint8_t>& payload, Message* out) {
  M m;
  ArgReader r(payload.data() + 4, payload.size() - 4);
  bool ok = true;
  M::Fields(m, [&](const char*, auto& v) { ok = ok && r.Get(&v); });
  if (!ok || r.remaining() != 0) return DecodeStatus::kMalformed;
  *out = std::move(m);
  return DecodeStatus::kOk;
}

// Tries every alternative of the variant in turn: the one whose key matches decodes.
template <size_t I = 0>
DecodeStatus DecodeByKey(const CommandKey& key, const std::vector<uint8_t>& payload,
                         Message* out) {
  if constexpr (I == std::variant_size_v<Message>) {
    return DecodeStatus::kUnknown;
  } else {
    using M = std::variant_alternative_t<I, Message>;
    if (M::kKey == key) return DecodeOne<M>(payload, out);
    return DecodeByKey<I + 1>(key, payload, out);
  }
}

template <size_t... I>
std::vector<MessageInfo> Infos(std::index_sequence<I...>) {
  return {MessageInfo{std::variant_alternative_t<I, Message>::kKey,
                      std::variant_alternative_t<I, Message>::kName,
                      std::variant_alternative_t<I, Message>::kBuffer}...};
}

}  // namespace

const char* FlyingStateName(int32_t state) {
  static const char* const kNames[] = {"landed",    "takingoff",   "hovering",
                                       "flying",    "landing",     "emergency",
                                       "usertakeoff", "motor_ramping", "emergency_landing"};
  if (state < 0 || state > kEmergencyLanding) return "unknown";
  return kNames[state];
}

std::vector<uint8_t> EncodeCommand(const Message& m) {
  return std::visit([](const auto& v) { return EncodeOne(v); }, m);
}

DecodeStatus DecodeCommand(const std::vector<uint8_t>& payload, Message* out) {
  CommandKey key;
  if (!ReadCommandKey(payload, &key)) return DecodeStatus::kMalformed;
  return DecodeByKey(key, payload, out);
}

CommandKey MessageKey(const Message& m) {
  return std::visit([](const auto& v) { return std::decay_t<decltype(v)>::kKey; }, m);
}

const char* MessageName(const Message& m) {
  return std::visit([](const auto& v) { return std::decay_t<decltype(v)>::kName; }, m);
}

uint8_t MessageBuffer(const Message& m) {
  return std::visit([](const auto& v) { return std::decay_t<decltype(v)>::kBuffer; }, m);
}

std::vector<MessageInfo> KnownMessages() {
  return Infos(std::make_index_sequence<std::variant_size_v<Message>>{});
}

}  // namespace doac::arsdk
