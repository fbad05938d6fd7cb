// The MAVLink common-dialect messages doac speaks, as plain structs, with
// their wire layout (fields sorted by type size, extensions last) taken from
// mavlink-mappings. Pack() gives a full-length payload; Unpack() reads a
// zero-extended one (wire.h's Parser provides that).
#ifndef DOAC_MAVLINK_MESSAGES_H_
#define DOAC_MAVLINK_MESSAGES_H_

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/types.h"
#include "mavlink/wire.h"

namespace doac::mavlink {

// Enum values used by doac (MAVLink common / minimal).
enum : uint8_t {
  kMavTypeQuadrotor = 2,
  kMavTypeGcs = 6,
  kMavAutopilotGeneric = 0,
  kMavAutopilotArdupilot = 3,
  kMavAutopilotInvalid = 8,
  kMavAutopilotPx4 = 12,
  kMavStateStandby = 3,
  kMavStateActive = 4,
  kModeFlagCustomModeEnabled = 1,
  kModeFlagGuidedEnabled = 8,
  kModeFlagSafetyArmed = 128,
  kFrameLocalNed = 1,
  kFrameBodyNed = 8,
  kFrameBodyOffsetNed = 9,
  kResultAccepted = 0,
  kResultTemporarilyRejected = 1,
  kResultDenied = 2,
  kResultUnsupported = 3,
  kResultFailed = 4,
  kResultInProgress = 5,
  kResultCancelled = 6,
  kSeverityEmergency = 0,
  kSeverityAlert = 1,
  kSeverityCritical = 2,
  kSeverityError = 3,
  kSeverityWarning = 4,
  kSeverityNotice = 5,
  kSeverityInfo = 6,
  kSeverityDebug = 7,
};
enum : uint16_t {
  kCmdNavReturnToLaunch = 20,
  kCmdNavLand = 21,
  kCmdNavTakeoff = 22,
  kCmdDoSetMode = 176,
  kCmdDoDigicamControl = 203,
  kCmdComponentArmDisarm = 400,
  kCmdImageStartCapture = 2000,
};
// POSITION_TARGET_TYPEMASK: velocity + yaw rate only (ignore position,
// acceleration and yaw): 0b0000'0101'1100'0111.
constexpr uint16_t kTypeMaskVelocityYawRate = 1 | 2 | 4 | 64 | 128 | 256 | 1024;

struct Heartbeat {
  static constexpr uint32_t kId = 0;
  uint32_t custom_mode = 0;
  uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0, mavlink_version = 3;
};
struct SysStatus {
  static constexpr uint32_t kId = 1;
  uint32_t sensors_present = 0, sensors_enabled = 0, sensors_health = 0;
  uint16_t load = 0, voltage_battery = 0;  // permille, mV
  int16_t current_battery = -1;            // cA, -1 unknown
  uint16_t drop_rate_comm = 0, errors_comm = 0;
  uint16_t errors_count[4] = {0, 0, 0, 0};
  int8_t battery_remaining = -1;  // percent, -1 unknown
  // extensions
  uint32_t sensors_present_ext = 0, sensors_enabled_ext = 0, sensors_health_ext = 0;
};
struct Attitude {
  static constexpr uint32_t kId = 30;
  uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0, rollspeed = 0, pitchspeed = 0, yawspeed = 0;
};
struct LocalPositionNed {
  static constexpr uint32_t kId = 32;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
};
struct GlobalPositionInt {
  static constexpr uint32_t kId = 33;
  uint32_t time_boot_ms = 0;
  int32_t lat = 0, lon = 0;           // degE7
  int32_t alt = 0, relative_alt = 0;  // mm
  int16_t vx = 0, vy = 0, vz = 0;     // cm/s
  uint16_t hdg = 0;                   // cdeg, 65535 unknown
};
struct CommandLong {
  static constexpr uint32_t kId = 76;
  float param[7] = {0, 0, 0, 0, 0, 0, 0};
  uint16_t command = 0;
  uint8_t target_system = 0, target_component = 0, confirmation = 0;
};
struct CommandAck {
  static constexpr uint32_t kId = 77;
  uint16_t command = 0;
  uint8_t result = 0;
  // extensions
  uint8_t progress = 0;
  int32_t result_param2 = 0;
  uint8_t target_system = 0, target_component = 0;
};
struct SetPositionTargetLocalNed {
  static constexpr uint32_t kId = 84;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0;
  float yaw = 0, yaw_rate = 0;
  uint16_t type_mask = 0;
  uint8_t target_system = 0, target_component = 0, coordinate_frame = 0;
};
struct PositionTargetLocalNed {
  static constexpr uint32_t kId = 85;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0;
  float yaw = 0, yaw_rate = 0;
  uint16_t type_mask = 0;
  uint8_t coordinate_frame = 0;
};
struct StatusText {
  static constexpr uint32_t kId = 253;
  uint8_t severity = 0;
  std::string text;  // at most 50 bytes on the wire
  // extensions
  uint16_t id = 0;
  uint8_t chunk_seq = 0;
};
struct CameraImageCaptured {
  static constexpr uint32_t kId = 263;
  uint64_t time_utc = 0;  // us since the epoch
  uint32_t time_boot_ms = 0;
  int32_t lat = 0, lon = 0, alt = 0, relative_alt = 0;
  float q[4] = {1, 0, 0, 0};
  int32_t image_index = 0;
  uint8_t camera_id = 0;
  int8_t capture_result = 0;
  std::string file_url;  // at most 205 bytes
};

using Message = std::variant<Heartbeat, SysStatus, Attitude, LocalPositionNed, GlobalPositionInt,
                             CommandLong, CommandAck, SetPositionTargetLocalNed,
                             PositionTargetLocalNed, StatusText, CameraImageCaptured>;

// Full-length payloads (max_len bytes).
std::vector<uint8_t> Pack(const Message& m);
// The message id of whichever alternative `m` holds.
uint32_t MessageId(const Message& m);
// Decodes a frame of a known message; nullopt for any other id or a
// payload shorter than max_len (frames from Parser always have it).
std::optional<Message> Unpack(const Frame& f);

// Builds a frame ready for EncodeV2.
Frame MakeFrame(const Message& m, uint8_t sysid, uint8_t compid, uint8_t seq);

// STATUSTEXT for `text` of any length, as the MAVLink spec chunks it: one
// message with id 0 when it fits in 50 bytes; otherwise 50-byte chunks that
// share the nonzero `id` (0 becomes 1), chunk_seq counting from 0, the last
// one shorter than 50 bytes (an empty chunk follows a text that fills its
// last chunk exactly). At most 256 chunks; longer text is cut.
std::vector<StatusText> StatusTextChunks(uint8_t severity, const std::string& text, uint16_t id);

// CAMERA_IMAGE_CAPTURED for image `image_index` (counted from 1) taken at
// `tel`'s position: lat/lon (degE7) when it has GPS, altitudes (mm), the
// camera's attitude quaternion from its heading and gimbal pitch, capture
// result 1 and the image's file name as file_url (cut to 205 bytes).
CameraImageCaptured ImageCapturedMessage(const Telemetry& tel, int32_t image_index,
                                         const std::string& file_url, uint32_t time_boot_ms,
                                         uint64_t time_utc_us);

}  // namespace doac::mavlink

#endif  // DOAC_MAVLINK_MESSAGES_H_
