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
DecodeStatus DecodeByKey(const CommandKey& key, const std::vector<uint8_t>& payload, Message* out) {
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
  static const char* const kNames[] = {"landed",      "takingoff",     "hovering",
                                       "flying",      "landing",       "emergency",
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

std::vector<Message> SampleMessages() {
  std::vector<Message> out;
  out.push_back(FlatTrim{});
  out.push_back(TakeOff{});
  out.push_back(Pcmd{1, -25, 40, -7, 100, 0x2A00BEEF});
  out.push_back(Landing{});
  out.push_back(Emergency{});
  out.push_back(NavigateHome{1});
  out.push_back(MoveBy{2.5f, -1.25f, -0.5f, 0.7853982f});
  out.push_back(SetMaxTilt{17.5f});
  out.push_back(SetMaxVerticalSpeed{1.25f});
  out.push_back(SetMaxRotationSpeed{90.0f});
  out.push_back(AllSettings{});
  out.push_back(AllStates{});
  out.push_back(TakePhoto{0});
  out.push_back(AllSettingsChanged{});
  out.push_back(AllStatesChanged{});
  out.push_back(BatteryStateChanged{87});
  out.push_back(FlyingStateChanged{kFlying});
  out.push_back(NavigateHomeStateChanged{kHomeInProgress, kReasonLowBattery});
  out.push_back(PositionChanged{0.2912345678901, 36.9012345678901, 1815.25});
  out.push_back(SpeedChanged{1.5f, -0.25f, 0.125f});
  out.push_back(AttitudeChanged{0.03125f, -0.0625f, -2.5f});
  out.push_back(AltitudeChanged{14.875});
  out.push_back(MoveByEnd{2.5f, -1.0f, -0.5f, 0.75f, kMoveInterrupted});
  out.push_back(MaxTiltChanged{20.0f, 5.0f, 40.0f});
  out.push_back(MaxVerticalSpeedChanged{2.0f, 0.5f, 4.0f});
  out.push_back(MaxRotationSpeedChanged{60.0f, 10.0f, 200.0f});
  out.push_back(HomeChanged{0.29, 36.9, 1800.0});
  GimbalAttitude g;
  g.yaw_frame_of_reference = kFrameNone;
  g.pitch_frame_of_reference = kFrameAbsolute;
  g.roll_frame_of_reference = kFrameAbsolute;
  g.yaw_relative = 1.5f;
  g.pitch_relative = -28.5f;
  g.roll_relative = 0.25f;
  g.yaw_absolute = 181.0f;
  g.pitch_absolute = -30.0f;
  g.roll_absolute = -0.5f;
  out.push_back(g);
  PhotoProgress p;
  p.result = kPhotoSaved;
  p.photo_count = 1;
  p.media_id = "10000042";
  out.push_back(p);
  out.push_back(SetPilotingSource{kPilotingController});
  out.push_back(PilotingSourceChanged{kPilotingSkyController});
  return out;
}

}  // namespace doac::arsdk
