#include "arsdk/messages.h"

#include <gtest/gtest.h>

#include <set>

#include "arsdk/messages_json.h"

namespace doac::arsdk {
namespace {

template <class M>
M RoundTrip(const M& m) {
  Message out;
  EXPECT_EQ(DecodeCommand(EncodeCommand(m), &out), DecodeStatus::kOk) << M::kName;
  EXPECT_TRUE(std::holds_alternative<M>(out)) << M::kName;
  return std::get<M>(out);
}

TEST(ArsdkMessages, PcmdHasTheXmlLayout) {
  Pcmd p;
  p.flag = 1;
  p.roll = -20;
  p.pitch = 50;
  p.yaw = 7;
  p.gaz = -100;
  p.timestamp_and_seq = 0x01000203;
  const std::vector<uint8_t> want = {1, 0, 2, 0, 1, 0xEC, 50, 7, 0x9C, 3, 2, 0, 1};
  EXPECT_EQ(EncodeCommand(p), want);
  const Pcmd q = RoundTrip(p);
  EXPECT_EQ(q.roll, -20);
  EXPECT_EQ(q.gaz, -100);
  EXPECT_EQ(q.timestamp_and_seq, 0x01000203u);
  EXPECT_EQ(MessageBuffer(p), kBufferC2dNonAck);
}

TEST(ArsdkMessages, EventsRoundTrip) {
  PositionChanged pos;
  pos.latitude = 0.2912345678;
  pos.longitude = 36.9;
  pos.altitude = 1815.5;
  const PositionChanged p2 = RoundTrip(pos);
  EXPECT_EQ(p2.latitude, pos.latitude);
  EXPECT_EQ(p2.altitude, pos.altitude);
  EXPECT_EQ(EncodeCommand(pos).size(), 4u + 24u);

  GimbalAttitude g;
  g.gimbal_id = 0;
  g.pitch_frame_of_reference = kFrameAbsolute;
  g.pitch_absolute = -30.5f;
  EXPECT_EQ(EncodeCommand(g).size(), 4u + 1 + 3 * 4 + 6 * 4);
  EXPECT_EQ(RoundTrip(g).pitch_absolute, -30.5f);
  EXPECT_EQ(MessageBuffer(g), kBufferD2cNavdata);

  PhotoProgress ph;
  ph.result = kPhotoSaved;
  ph.photo_count = 1;
  ph.media_id = "10000007";
  const PhotoProgress ph2 = RoundTrip(ph);
  EXPECT_EQ(ph2.media_id, "10000007");
  EXPECT_EQ(ph2.result, kPhotoSaved);

  FlyingStateChanged fs;
  fs.state = kHovering;
  EXPECT_EQ(RoundTrip(fs).state, kHovering);
  EXPECT_EQ(EncodeCommand(fs), (std::vector<uint8_t>{1, 4, 1, 0, 2, 0, 0, 0}));
  EXPECT_STREQ(FlyingStateName(kHovering), "hovering");
  EXPECT_STREQ(FlyingStateName(42), "unknown");
}

TEST(ArsdkMessages, UnknownAndMalformedCommandsAreReportedNotThrown) {
  Message m;
  EXPECT_EQ(DecodeCommand({1, 4}, &m), DecodeStatus::kMalformed);              // no header
  EXPECT_EQ(DecodeCommand({1, 99, 3, 0}, &m), DecodeStatus::kUnknown);         // no such class
  EXPECT_EQ(DecodeCommand({1, 4, 4, 0, 1, 2}, &m), DecodeStatus::kMalformed);  // short args
  std::vector<uint8_t> takeoff = EncodeCommand(TakeOff{});
  takeoff.push_back(0);  // trailing byte: not what the XML defines
  EXPECT_EQ(DecodeCommand(takeoff, &m), DecodeStatus::kMalformed);
  std::vector<uint8_t> photo = EncodeCommand(PhotoProgress{});
  photo.pop_back();  // string without its NUL
  EXPECT_EQ(DecodeCommand(photo, &m), DecodeStatus::kMalformed);
}

TEST(ArsdkMessages, KeysAreUniqueAndNamesComeFromTheXml) {
  std::set<uint32_t> keys;
  for (const MessageInfo& i : KnownMessages()) {
    EXPECT_TRUE(keys.insert(i.key.packed()).second) << i.name;
  }
  EXPECT_EQ(keys.size(), std::variant_size_v<Message>);
  EXPECT_STREQ(MessageName(Message(MoveBy{})), "ardrone3.Piloting.moveBy");
  EXPECT_EQ(MessageKey(Message(TakePhoto{})), (CommandKey{143, 0, 39}));
  EXPECT_EQ(MessageBuffer(Message(Emergency{})), kBufferC2dEmergency);
}

TEST(ArsdkMessages, JsonUsesXmlArgumentNames) {
  SpeedChanged s;
  s.speed_x = 1.5f;
  const Json j = MessageToJson(s);
  EXPECT_EQ(j["msg"], "ardrone3.PilotingState.SpeedChanged");
  EXPECT_EQ(j["speedX"].get<double>(), 1.5);
  Pcmd p;
  p.roll = -3;
  EXPECT_EQ(MessageToJson(p)["roll"].get<int>(), -3);  // a number, not a char
}

}  // namespace
}  // namespace doac::arsdk

namespace doac::arsdk {
namespace {

TEST(ArsdkMessages, EverySampleRoundTripsByteForByte) {
  const auto samples = SampleMessages();
  EXPECT_EQ(samples.size(), std::variant_size_v<Message>);  // one of each
  for (const Message& m : samples) {
    const std::vector<uint8_t> b = EncodeCommand(m);
    Message back;
    ASSERT_EQ(DecodeCommand(b, &back), DecodeStatus::kOk) << MessageName(m);
    EXPECT_EQ(back.index(), m.index());
    EXPECT_EQ(EncodeCommand(back), b) << MessageName(m);
    // Every strict prefix is malformed, never a crash.
    for (size_t n = 4; n < b.size(); ++n) {
      Message x;
      EXPECT_EQ(DecodeCommand(std::vector<uint8_t>(b.begin(), b.begin() + n), &x),
                DecodeStatus::kMalformed)
          << MessageName(m) << " " << n;
    }
  }
}

}  // namespace
}  // namespace doac::arsdk
