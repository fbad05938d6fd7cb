#include "mavlink/messages.h"

#include <cmath>
#include <cstring>
#include <type_traits>

namespace doac::mavlink {
namespace {

// Little-endian writer into a payload buffer.
class Writer {
 public:
  explicit Writer(std::vector<uint8_t>* out) : out_(out) {}
  template <typename T>
  void operator()(T& v) {
    static_assert(std::is_arithmetic_v<T>);
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the build targets little-endian hosts
    out_->insert(out_->end(), b, b + sizeof(T));
  }
  void Chars(std::string& s, size_t n) {
    for (size_t i = 0; i < n; ++i) out_->push_back(i < s.size() ? s[i] : 0);
  }

 private:
  std::vector<uint8_t>* out_;
};

// Little-endian reader over a zero-extended payload.
class Reader {
 public:
  explicit Reader(const std::vector<uint8_t>& in) : in_(in) {}
  template <typename T>
  void operator()(T& v) {
    static_assert(std::is_arithmetic_v<T>);
    if (pos_ + sizeof(T) <= in_.size()) std::memcpy(&v, &in_[pos_], sizeof(T));
    pos_ += sizeof(T);
  }
  void Chars(std::string& s, size_t n) {
    s.clear();
    for (size_t i = 0; i < n && pos_ + i < in_.size() && in_[pos_ + i]; ++i) {
      s.push_back(static_cast<char>(in_[pos_ + i]));
    }
    pos_ += n;
  }

 private:
  const std::vector<uint8_t>& in_;
  size_t pos_ = 0;
};

// One layout per message, shared by Pack and Unpack: wire order as in
// mavlink-mappings (sorted by type size, extensions last).
template <class IO>
void Layout(IO& io, Heartbeat& m) {
  io(m.custom_mode), io(m.type), io(m.autopilot), io(m.base_mode), io(m.system_status);
  io(m.mavlink_version);
}
template <class IO>
void Layout(IO& io, SysStatus& m) {
  io(m.sensors_present), io(m.sensors_enabled), io(m.sensors_health), io(m.load);
  io(m.voltage_battery), io(m.current_battery), io(m.drop_rate_comm), io(m.errors_comm);
  for (auto& e : m.errors_count) io(e);
  io(m.battery_remaining);
  io(m.sensors_present_ext), io(m.sensors_enabled_ext), io(m.sensors_health_ext);
}
template <class IO>
void Layout(IO& io, Attitude& m) {
  io(m.time_boot_ms), io(m.roll), io(m.pitch), io(m.yaw), io(m.rollspeed), io(m.pitchspeed);
  io(m.yawspeed);
}
template <class IO>
void Layout(IO& io, LocalPositionNed& m) {
  io(m.time_boot_ms), io(m.x), io(m.y), io(m.z), io(m.vx), io(m.vy), io(m.vz);
}
template <class IO>
void Layout(IO& io, GlobalPositionInt& m) {
  io(m.time_boot_ms), io(m.lat), io(m.lon), io(m.alt), io(m.relative_alt), io(m.vx), io(m.vy);
  io(m.vz), io(m.hdg);
}
template <class IO>
void Layout(IO& io, CommandLong& m) {
  for (auto& p : m.param) io(p);
  io(m.command), io(m.target_system), io(m.target_component), io(m.confirmation);
}
template <class IO>
void Layout(IO& io, CommandAck& m) {
  io(m.command), io(m.result);
  io(m.progress), io(m.result_param2), io(m.target_system), io(m.target_component);
}
template <class IO>
void Layout(IO& io, SetPositionTargetLocalNed& m) {
  io(m.time_boot_ms), io(m.x), io(m.y), io(m.z), io(m.vx), io(m.vy), io(m.vz), io(m.afx);
  io(m.afy), io(m.afz), io(m.yaw), io(m.yaw_rate), io(m.type_mask), io(m.target_system);
  io(m.target_component), io(m.coordinate_frame);
}
template <class IO>
void Layout(IO& io, PositionTargetLocalNed& m) {
  io(m.time_boot_ms), io(m.x), io(m.y), io(m.z), io(m.vx), io(m.vy), io(m.vz), io(m.afx);
  io(m.afy), io(m.afz), io(m.yaw), io(m.yaw_rate), io(m.type_mask), io(m.coordinate_frame);
}
template <class IO>
void Layout(IO& io, StatusText& m) {
  io(m.severity);
  io.Chars(m.text, 50);
  io(m.id), io(m.chunk_seq);
}
template <class IO>
void Layout(IO& io, CameraImageCaptured& m) {
  io(m.time_utc), io(m.time_boot_ms), io(m.lat), io(m.lon), io(m.alt), io(m.relative_alt);
  for (auto& q : m.q) io(q);
  io(m.image_index), io(m.camera_id), io(m.capture_result);
  io.Chars(m.file_url, 205);
}

template <class M>
std::optional<Message> Read(const Frame& f) {
  M m;
  Reader r(f.payload);
  Layout(r, m);
  return Message(std::move(m));
}

}  // namespace

std::vector<uint8_t> Pack(const Message& m) {
  std::vector<uint8_t> out;
  out.reserve(64);
  std::visit(
      [&](auto msg) {  // a copy: Layout takes non-const references
        Writer w(&out);
        Layout(w, msg);
      },
      m);
  return out;
}

uint32_t MessageId(const Message& m) {
  return std::visit([](const auto& msg) { return std::decay_t<decltype(msg)>::kId; }, m);
}

std::optional<Message> Unpack(const Frame& f) {
  const MessageInfo* info = FindMessage(f.msgid);
  if (!info || f.payload.size() < info->max_len) return std::nullopt;
  switch (f.msgid) {
    case Heartbeat::kId:
      return Read<Heartbeat>(f);
    case SysStatus::kId:
      return Read<SysStatus>(f);
    case Attitude::kId:
      return Read<Attitude>(f);
    case LocalPositionNed::kId:
      return Read<LocalPositionNed>(f);
    case GlobalPositionInt::kId:
      return Read<GlobalPositionInt>(f);
    case CommandLong::kId:
      return Read<CommandLong>(f);
    case CommandAck::kId:
      return Read<CommandAck>(f);
    case SetPositionTargetLocalNed::kId:
      return Read<SetPositionTargetLocalNed>(f);
    case PositionTargetLocalNed::kId:
      return Read<PositionTargetLocalNed>(f);
    case StatusText::kId:
      return Read<StatusText>(f);
    case CameraImageCaptured::kId:
      return Read<CameraImageCaptured>(f);
  }
  return std::nullopt;
}

Frame MakeFrame(const Message& m, uint8_t sysid, uint8_t compid, uint8_t seq) {
  Frame f;
  f.sysid = sysid;
  f.compid = compid;
  f.seq = seq;
  f.msgid = MessageId(m);
  f.payload = Pack(m);
  return f;
}

std::vector<StatusText> StatusTextChunks(uint8_t severity, const std::string& text, uint16_t id) {
  constexpr size_t kChunk = 50, kMaxChunks = 256;
  std::vector<StatusText> out;
  if (text.size() <= kChunk) {
    StatusText m;
    m.severity = severity;
    m.text = text;
    out.push_back(m);
    return out;
  }
  const std::string t = text.substr(0, kChunk * kMaxChunks - 1);
  for (size_t pos = 0; out.size() < kMaxChunks; pos += kChunk) {
    StatusText m;
    m.severity = severity;
    m.text = pos < t.size() ? t.substr(pos, kChunk) : std::string();
    m.id = id == 0 ? 1 : id;
    m.chunk_seq = static_cast<uint8_t>(out.size());
    out.push_back(m);
    if (out.back().text.size() < kChunk) break;
  }
  return out;
}

CameraImageCaptured ImageCapturedMessage(const Telemetry& tel, int32_t image_index,
                                         const std::string& file_url, uint32_t time_boot_ms,
                                         uint64_t time_utc_us) {
  CameraImageCaptured m;
  m.time_utc = time_utc_us;
  m.time_boot_ms = time_boot_ms;
  if (tel.has_gps) {
    m.lat = static_cast<int32_t>(std::lround(tel.lat_deg * 1e7));
    m.lon = static_cast<int32_t>(std::lround(tel.lon_deg * 1e7));
    m.alt = static_cast<int32_t>(std::lround(tel.alt_abs_m * 1e3));
  }
  m.relative_alt = static_cast<int32_t>(std::lround(tel.alt_rel_m * 1e3));
  // Camera attitude: yaw about down, then pitch about the camera's right
  // axis (aerospace z-y-x with zero roll), as a Hamilton quaternion w,x,y,z.
  const double yaw = std::isfinite(tel.yaw_rad) ? tel.yaw_rad : 0.0;
  const double pitch =
      std::isfinite(tel.gimbal_pitch_deg) ? tel.gimbal_pitch_deg * M_PI / 180.0 : 0.0;
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  const double cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  m.q[0] = static_cast<float>(cy * cp);
  m.q[1] = static_cast<float>(-sy * sp);
  m.q[2] = static_cast<float>(cy * sp);
  m.q[3] = static_cast<float>(sy * cp);
  m.image_index = image_index;
  m.camera_id = 1;
  m.capture_result = 1;
  m.file_url = file_url.substr(0, 205);
  return m;
}

}  // namespace doac::mavlink
