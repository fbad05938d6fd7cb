#include "mavlink/messages.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace doac::mavlink {
namespace {

template <class M>
M RoundTrip(const M& m) {
  const auto bytes = EncodeV2(MakeFrame(m, 1, 1, 0));
  EXPECT_FALSE(bytes.empty());
  Parser p;
  std::vector<Frame> out;
  p.Push(bytes.data(), bytes.size(), &out);
  EXPECT_EQ(out.size(), 1u);
  if (out.empty()) return M{};
  auto msg = Unpack(out[0]);
  EXPECT_TRUE(msg);
  return std::get<M>(*msg);
}

TEST(Messages, PayloadLengthsMatchTheDialect) {
  for (const Message& m :
       {Message(Heartbeat{}), Message(SysStatus{}), Message(Attitude{}),
        Message(LocalPositionNed{}), Message(GlobalPositionInt{}), Message(CommandLong{}),
        Message(CommandAck{}), Message(SetPositionTargetLocalNed{}),
        Message(PositionTargetLocalNed{}), Message(StatusText{}), Message(CameraImageCaptured{})}) {
    const MessageInfo* info = FindMessage(MessageId(m));
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(Pack(m).size(), info->max_len) << info->name;
  }
}

TEST(Messages, HeartbeatRoundTrip) {
  Heartbeat h;
  h.custom_mode = 0x06040000;  // PX4 offboard
  h.type = kMavTypeQuadrotor;
  h.autopilot = kMavAutopilotPx4;
  h.base_mode = kModeFlagCustomModeEnabled | kModeFlagSafetyArmed;
  h.system_status = kMavStateActive;
  const Heartbeat r = RoundTrip(h);
  EXPECT_EQ(r.custom_mode, h.custom_mode);
  EXPECT_EQ(r.type, h.type);
  EXPECT_EQ(r.autopilot, h.autopilot);
  EXPECT_EQ(r.base_mode, h.base_mode);
  EXPECT_EQ(r.system_status, h.system_status);
  EXPECT_EQ(r.mavlink_version, 3);
}

TEST(Messages, SysStatusWithExtensions) {
  SysStatus s;
  s.voltage_battery = 15800;
  s.current_battery = -1;
  s.battery_remaining = 57;
  s.errors_count[3] = 9;
  s.sensors_health_ext = 0xABCDEF;
  const SysStatus r = RoundTrip(s);
  EXPECT_EQ(r.voltage_battery, 15800);
  EXPECT_EQ(r.current_battery, -1);
  EXPECT_EQ(r.battery_remaining, 57);
  EXPECT_EQ(r.errors_count[3], 9);
  EXPECT_EQ(r.sensors_health_ext, 0xABCDEFu);
}

TEST(Messages, SetpointRoundTripFieldOrder) {
  SetPositionTargetLocalNed s;
  s.time_boot_ms = 1234;
  s.vx = 1.5f;
  s.vy = -0.5f;
  s.vz = 0.25f;
  s.yaw_rate = 0.3f;
  s.type_mask = kTypeMaskVelocityYawRate;
  s.target_system = 1;
  s.target_component = 1;
  s.coordinate_frame = kFrameBodyOffsetNed;
  const auto payload = Pack(s);
  // Wire offsets from the dialect: vx at 16, yaw_rate at 44, type_mask 48, frame 52.
  float vx;
  std::memcpy(&vx, &payload[16], 4);
  EXPECT_FLOAT_EQ(vx, 1.5f);
  EXPECT_EQ(payload[48] | (payload[49] << 8), kTypeMaskVelocityYawRate);
  EXPECT_EQ(payload[52], kFrameBodyOffsetNed);
  const auto r = RoundTrip(s);
  EXPECT_FLOAT_EQ(r.vy, -0.5f);
  EXPECT_FLOAT_EQ(r.yaw_rate, 0.3f);
  EXPECT_EQ(r.type_mask, kTypeMaskVelocityYawRate);
  EXPECT_EQ(r.coordinate_frame, kFrameBodyOffsetNed);
  EXPECT_EQ(kTypeMaskVelocityYawRate, 0x05C7);
}

TEST(Messages, CommandLongAndAck) {
  CommandLong c;
  c.command = kCmdNavTakeoff;
  c.param[6] = 20.f;
  c.target_system = 1;
  c.confirmation = 2;
  const auto r = RoundTrip(c);
  EXPECT_EQ(r.command, kCmdNavTakeoff);
  EXPECT_FLOAT_EQ(r.param[6], 20.f);
  EXPECT_EQ(r.confirmation, 2);
  CommandAck a;
  a.command = kCmdImageStartCapture;
  a.result = kResultDenied;
  a.result_param2 = -7;
  a.target_component = 190;
  const auto ra = RoundTrip(a);
  EXPECT_EQ(ra.command, kCmdImageStartCapture);
  EXPECT_EQ(ra.result, kResultDenied);
  EXPECT_EQ(ra.result_param2, -7);
  EXPECT_EQ(ra.target_component, 190);
}

TEST(Messages, TelemetryRoundTrips) {
  Attitude a;
  a.roll = 0.1f;
  a.yaw = -2.5f;
  a.yawspeed = 0.05f;
  EXPECT_FLOAT_EQ(RoundTrip(a).yaw, -2.5f);
  GlobalPositionInt g;
  g.lat = -12345678;
  g.lon = 365432100;
  g.relative_alt = 30000;
  g.hdg = 27000;
  g.vz = -40;
  const auto rg = RoundTrip(g);
  EXPECT_EQ(rg.lat, -12345678);
  EXPECT_EQ(rg.lon, 365432100);
  EXPECT_EQ(rg.relative_alt, 30000);
  EXPECT_EQ(rg.hdg, 27000);
  EXPECT_EQ(rg.vz, -40);
  PositionTargetLocalNed p;
  p.vx = 2.f;
  p.coordinate_frame = kFrameLocalNed;
  EXPECT_FLOAT_EQ(RoundTrip(p).vx, 2.f);
  LocalPositionNed l;
  l.y = -3.f;
  EXPECT_FLOAT_EQ(RoundTrip(l).y, -3.f);
}

TEST(Messages, StringsAreTruncatedAndTerminated) {
  StatusText s;
  s.severity = kSeverityWarning;
  s.text = std::string(60, 'x');  // longer than 50
  s.id = 3;
  const auto r = RoundTrip(s);
  EXPECT_EQ(r.text, std::string(50, 'x'));
  EXPECT_EQ(r.id, 3);
  s.text = "offboard";
  EXPECT_EQ(RoundTrip(s).text, "offboard");
  CameraImageCaptured c;
  c.image_index = 12;
  c.capture_result = 1;
  c.q[0] = 0.5f;
  c.file_url = "file:///capture_0012.jpg";
  const auto rc = RoundTrip(c);
  EXPECT_EQ(rc.image_index, 12);
  EXPECT_EQ(rc.capture_result, 1);
  EXPECT_FLOAT_EQ(rc.q[0], 0.5f);
  EXPECT_EQ(rc.file_url, c.file_url);
}

TEST(Messages, StatusTextFitsOneMessageUpTo50Bytes) {
  const auto one = StatusTextChunks(kSeverityInfo, "doac: APPROACH", 9);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].id, 0);  // unchunked
  EXPECT_EQ(one[0].severity, kSeverityInfo);
  EXPECT_EQ(RoundTrip(one[0]).text, "doac: APPROACH");
  ASSERT_EQ(StatusTextChunks(kSeverityInfo, std::string(50, 'a'), 9).size(), 1u);
}

TEST(Messages, LongStatusTextIsChunkedAndReassembles) {
  std::string text;
  for (int i = 0; i < 12; ++i) text += "chunk" + std::to_string(i) + " ";  // 80 bytes
  const auto chunks = StatusTextChunks(kSeverityWarning, text, 0);
  ASSERT_EQ(chunks.size(), 2u);
  std::string joined;
  for (size_t i = 0; i < chunks.size(); ++i) {
    const StatusText r = RoundTrip(chunks[i]);
    EXPECT_EQ(r.id, 1);  // id 0 means unchunked, so a chunked text gets 1
    EXPECT_EQ(r.chunk_seq, i);
    EXPECT_EQ(r.severity, kSeverityWarning);
    joined += r.text;
  }
  EXPECT_EQ(joined, text);
  EXPECT_LT(chunks.back().text.size(), 50u);
  // A text filling its chunks exactly ends with an empty terminating chunk.
  const auto exact = StatusTextChunks(kSeverityWarning, std::string(100, 'q'), 5);
  ASSERT_EQ(exact.size(), 3u);
  EXPECT_TRUE(exact[2].text.empty());
  EXPECT_EQ(exact[2].chunk_seq, 2);
  EXPECT_EQ(exact[2].id, 5);
}

TEST(Messages, ImageCapturedCarriesPositionAndFileName) {
  Telemetry tel;
  tel.has_gps = true;
  tel.lat_deg = -1.5, tel.lon_deg = 36.75, tel.alt_abs_m = 1700.5, tel.alt_rel_m = 30.25;
  tel.yaw_rad = M_PI / 2, tel.gimbal_pitch_deg = -90;
  const auto r = RoundTrip(ImageCapturedMessage(tel, 4, "capture_000100_id2.jpg", 3300, 17u));
  EXPECT_EQ(r.lat, -15000000);
  EXPECT_EQ(r.lon, 367500000);
  EXPECT_EQ(r.alt, 1700500);
  EXPECT_EQ(r.relative_alt, 30250);
  EXPECT_EQ(r.image_index, 4);
  EXPECT_EQ(r.capture_result, 1);
  EXPECT_EQ(r.time_boot_ms, 3300u);
  EXPECT_EQ(r.time_utc, 17u);
  EXPECT_EQ(r.file_url, "capture_000100_id2.jpg");
  // Camera straight down: its optical axis (x rotated by q) points down (NED +z).
  const double w = r.q[0], x = r.q[1], y = r.q[2], z = r.q[3];
  EXPECT_NEAR(w * w + x * x + y * y + z * z, 1.0, 1e-5);
  const double fx = 1 - 2 * (y * y + z * z), fy = 2 * (x * y + w * z), fz = 2 * (x * z - w * y);
  EXPECT_NEAR(fx, 0, 1e-5);
  EXPECT_NEAR(fy, 0, 1e-5);
  EXPECT_NEAR(fz, 1, 1e-5);
  // At the horizon the axis points along the heading (east).
  tel.gimbal_pitch_deg = 0;
  const auto h = ImageCapturedMessage(tel, 4, "", 0, 0);
  const double hw = h.q[0], hx = h.q[1], hy = h.q[2], hz = h.q[3];
  EXPECT_NEAR(2 * (hx * hy + hw * hz), 1, 1e-5);  // east component
  // Without GPS the position stays zero (unknown), the relative altitude is kept.
  tel.has_gps = false;
  const auto n = ImageCapturedMessage(tel, 5, std::string(300, 'f'), 0, 0);
  EXPECT_EQ(n.lat, 0);
  EXPECT_EQ(n.relative_alt, 30250);
  EXPECT_EQ(n.file_url.size(), 205u);
}

TEST(Messages, UnpackRefusesUnknownAndShortPayloads) {
  Frame f;
  f.msgid = 147;
  f.payload.assign(40, 0);
  EXPECT_FALSE(Unpack(f));
  f.msgid = Heartbeat::kId;
  f.payload.assign(4, 0);
  EXPECT_FALSE(Unpack(f));
}

}  // namespace
}  // namespace doac::mavlink
