#include "mavlink/messages_json.h"

#include "mavlink/wire.h"

namespace doac::mavlink {
namespace {

Json Named(uint32_t id) {
  const MessageInfo* info = FindMessage(id);
  return Json{{"msg", info ? info->name : "UNKNOWN"}};
}

Json ToJson(const Heartbeat& m) {
  Json j = Named(m.kId);
  j["custom_mode"] = m.custom_mode, j["type"] = m.type, j["autopilot"] = m.autopilot;
  j["base_mode"] = m.base_mode, j["system_status"] = m.system_status;
  j["mavlink_version"] = m.mavlink_version;
  return j;
}
Json ToJson(const SysStatus& m) {
  Json j = Named(m.kId);
  j["onboard_control_sensors_present"] = m.sensors_present;
  j["onboard_control_sensors_enabled"] = m.sensors_enabled;
  j["onboard_control_sensors_health"] = m.sensors_health;
  j["load"] = m.load, j["voltage_battery"] = m.voltage_battery;
  j["current_battery"] = m.current_battery, j["drop_rate_comm"] = m.drop_rate_comm;
  j["errors_comm"] = m.errors_comm;
  for (int i = 0; i < 4; ++i) j["errors_count" + std::to_string(i + 1)] = m.errors_count[i];
  j["battery_remaining"] = m.battery_remaining;
  j["onboard_control_sensors_present_extended"] = m.sensors_present_ext;
  j["onboard_control_sensors_enabled_extended"] = m.sensors_enabled_ext;
  j["onboard_control_sensors_health_extended"] = m.sensors_health_ext;
  return j;
}
Json ToJson(const Attitude& m) {
  Json j = Named(m.kId);
  j["time_boot_ms"] = m.time_boot_ms, j["roll"] = m.roll, j["pitch"] = m.pitch, j["yaw"] = m.yaw;
  j["rollspeed"] = m.rollspeed, j["pitchspeed"] = m.pitchspeed, j["yawspeed"] = m.yawspeed;
  return j;
}
Json ToJson(const LocalPositionNed& m) {
  Json j = Named(m.kId);
  j["time_boot_ms"] = m.time_boot_ms, j["x"] = m.x, j["y"] = m.y, j["z"] = m.z;
  j["vx"] = m.vx, j["vy"] = m.vy, j["vz"] = m.vz;
  return j;
}
Json ToJson(const GlobalPositionInt& m) {
  Json j = Named(m.kId);
  j["time_boot_ms"] = m.time_boot_ms, j["lat"] = m.lat, j["lon"] = m.lon, j["alt"] = m.alt;
  j["relative_alt"] = m.relative_alt, j["vx"] = m.vx, j["vy"] = m.vy, j["vz"] = m.vz;
  j["hdg"] = m.hdg;
  return j;
}
Json ToJson(const CommandLong& m) {
  Json j = Named(m.kId);
  for (int i = 0; i < 7; ++i) j["param" + std::to_string(i + 1)] = m.param[i];
  j["command"] = m.command, j["target_system"] = m.target_system;
  j["target_component"] = m.target_component, j["confirmation"] = m.confirmation;
  return j;
}
Json ToJson(const CommandAck& m) {
  Json j = Named(m.kId);
  j["command"] = m.command, j["result"] = m.result, j["progress"] = m.progress;
  j["result_param2"] = m.result_param2, j["target_system"] = m.target_system;
  j["target_component"] = m.target_component;
  return j;
}
template <class M>
void TargetFields(Json& j, const M& m) {
  j["time_boot_ms"] = m.time_boot_ms, j["x"] = m.x, j["y"] = m.y, j["z"] = m.z;
  j["vx"] = m.vx, j["vy"] = m.vy, j["vz"] = m.vz, j["afx"] = m.afx, j["afy"] = m.afy;
  j["afz"] = m.afz, j["yaw"] = m.yaw, j["yaw_rate"] = m.yaw_rate, j["type_mask"] = m.type_mask;
  j["coordinate_frame"] = m.coordinate_frame;
}
Json ToJson(const SetPositionTargetLocalNed& m) {
  Json j = Named(m.kId);
  TargetFields(j, m);
  j["target_system"] = m.target_system, j["target_component"] = m.target_component;
  return j;
}
Json ToJson(const PositionTargetLocalNed& m) {
  Json j = Named(m.kId);
  TargetFields(j, m);
  return j;
}
Json ToJson(const StatusText& m) {
  Json j = Named(m.kId);
  j["severity"] = m.severity, j["text"] = m.text, j["id"] = m.id, j["chunk_seq"] = m.chunk_seq;
  return j;
}
Json ToJson(const CameraImageCaptured& m) {
  Json j = Named(m.kId);
  // 64-bit values travel as strings: JSON readers disagree on big integers.
  j["time_utc"] = std::to_string(m.time_utc);
  j["time_boot_ms"] = m.time_boot_ms, j["lat"] = m.lat, j["lon"] = m.lon, j["alt"] = m.alt;
  j["relative_alt"] = m.relative_alt;
  j["q"] = {m.q[0], m.q[1], m.q[2], m.q[3]};
  j["image_index"] = m.image_index, j["camera_id"] = m.camera_id;
  j["capture_result"] = m.capture_result, j["file_url"] = m.file_url;
  return j;
}

}  // namespace

Json MessageToJson(const Message& m) {
  return std::visit([](const auto& msg) { return ToJson(msg); }, m);
}

std::vector<Message> SampleMessages() {
  std::vector<Message> v;
  Heartbeat hb;
  hb.custom_mode = 0x06040000;
  hb.type = kMavTypeQuadrotor;
  hb.autopilot = kMavAutopilotPx4;
  hb.base_mode = kModeFlagCustomModeEnabled | kModeFlagSafetyArmed;
  hb.system_status = kMavStateActive;
  v.push_back(hb);
  SysStatus s;
  s.sensors_present = 0x0123ABCD;
  s.sensors_enabled = 0x00FF00FF;
  s.sensors_health = 0xFFFFFFFE;
  s.load = 512;
  s.voltage_battery = 15870;
  s.current_battery = -1;
  s.drop_rate_comm = 3;
  s.errors_comm = 4;
  s.errors_count[0] = 1, s.errors_count[1] = 2, s.errors_count[2] = 65535, s.errors_count[3] = 7;
  s.battery_remaining = 63;
  v.push_back(s);  // extensions zero: trimmed on the wire
  s.sensors_health_ext = 0x11223344;
  v.push_back(s);
  Attitude a;
  a.time_boot_ms = 123456;
  a.roll = 0.015625f, a.pitch = -0.125f, a.yaw = 3.0f;
  a.rollspeed = 1e-3f, a.pitchspeed = -2.5f, a.yawspeed = 0.25f;
  v.push_back(a);
  LocalPositionNed l;
  l.time_boot_ms = 99;
  l.x = 12.5f, l.y = -7.25f, l.z = -30.f, l.vx = 1.f, l.vy = -0.5f, l.vz = 0.125f;
  v.push_back(l);
  GlobalPositionInt g;
  g.time_boot_ms = 4000000000u;
  g.lat = 431234567, g.lon = -1234567890;
  g.alt = 1650000, g.relative_alt = 30250, g.vx = -120, g.vy = 300, g.vz = -5, g.hdg = 35999;
  v.push_back(g);
  CommandLong c;
  c.command = kCmdNavTakeoff;
  for (int i = 0; i < 7; ++i) c.param[i] = 0.5f * static_cast<float>(i) - 1.f;
  c.target_system = 1, c.target_component = 1, c.confirmation = 1;
  v.push_back(c);
  c = CommandLong{};
  c.command = kCmdImageStartCapture;
  c.param[2] = 1.f;  // one image
  c.target_system = 1, c.target_component = 100;
  v.push_back(c);
  CommandAck ack;
  ack.command = kCmdComponentArmDisarm;
  ack.result = kResultAccepted;
  v.push_back(ack);
  ack.command = kCmdDoDigicamControl;
  ack.result = kResultDenied, ack.progress = 50, ack.result_param2 = -123456;
  ack.target_system = 255, ack.target_component = 190;
  v.push_back(ack);
  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 777;
  sp.vx = 2.f, sp.vy = -1.f, sp.vz = 0.5f, sp.yaw_rate = -0.3f;
  sp.type_mask = kTypeMaskVelocityYawRate;
  sp.target_system = 1, sp.target_component = 1, sp.coordinate_frame = kFrameBodyOffsetNed;
  v.push_back(sp);
  PositionTargetLocalNed pt;
  pt.time_boot_ms = 778;
  pt.x = 1.f, pt.y = 2.f, pt.z = 3.f, pt.vx = 2.f, pt.afz = -9.75f, pt.yaw = 1.5f;
  pt.yaw_rate = -0.3f, pt.type_mask = kTypeMaskVelocityYawRate;
  pt.coordinate_frame = kFrameLocalNed;
  v.push_back(pt);
  StatusText st;
  st.severity = kSeverityWarning;
  st.text = "doac: perception stale, hovering";
  v.push_back(st);
  st.text = std::string(50, 'Z');  // exactly full: no terminator on the wire
  st.id = 513, st.chunk_seq = 2;
  v.push_back(st);
  CameraImageCaptured ci;
  ci.time_utc = 1765630000123456ull;
  ci.time_boot_ms = 555;
  ci.lat = -12345678, ci.lon = 369876543, ci.alt = 1200000, ci.relative_alt = 30000;
  ci.q[0] = 0.5f, ci.q[1] = -0.5f, ci.q[2] = 0.25f, ci.q[3] = 0.75f;
  ci.image_index = 42, ci.camera_id = 1, ci.capture_result = 1;
  ci.file_url = "file:///captures/frame_000042.jpg";
  v.push_back(ci);
  // What doac sends a ground station during a mission: a chunked STATUSTEXT
  // and the CAMERA_IMAGE_CAPTURED of a capture, from the builders it uses.
  for (const StatusText& chunk : StatusTextChunks(
           kSeverityNotice,
           "doac: capture 3 of individual 7, left flank, ratio_threshold, quality 0.82", 77)) {
    v.push_back(chunk);
  }
  Telemetry tel;
  tel.has_gps = true;
  tel.lat_deg = -1.2921234, tel.lon_deg = 36.8219876, tel.alt_abs_m = 1695.25;
  tel.alt_rel_m = 30.5, tel.yaw_rad = 1.2, tel.gimbal_pitch_deg = -30;
  v.push_back(ImageCapturedMessage(tel, 3, "capture_000451_id7.jpg", 45100, 1765630045100000ull));
  return v;
}

}  // namespace doac::mavlink
