// The ARSDK commands and events doac speaks, with the project, class and
// command ids and argument types of Parrot's XML definitions
// (github.com/Parrot-Developers/arsdk-xml: xml/ardrone3.xml, xml/common.xml,
// xml/camera.xml, xml/gimbal.xml, xml/skyctrl.xml). Feature files (camera,
// gimbal) have no classes: their class id is 0. Enums travel as
// little-endian int32.
//
// Each message is a plain struct with its key, its XML name, the buffer its
// sender puts it on, and a Fields() list in wire order (names as in the XML),
// so one generic encoder, decoder and JSON writer serve them all.
//
//   std::vector<uint8_t> bytes = EncodeCommand(Pcmd{1, 0, 50, 0, 0, 0});
//   Message m;
//   if (DecodeCommand(bytes, &m) == DecodeStatus::kOk) ...
#ifndef DOAC_ARSDK_MESSAGES_H_
#define DOAC_ARSDK_MESSAGES_H_

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "arsdk/wire.h"

namespace doac::arsdk {

// ardrone3.PilotingState.FlyingStateChanged.state
enum FlyingState : int32_t {
  kLanded = 0,
  kTakingOff = 1,
  kHovering = 2,
  kFlying = 3,
  kLanding = 4,
  kEmergency = 5,
  kUserTakeOff = 6,
  kMotorRamping = 7,
  kEmergencyLanding = 8,
};
// "landed", "takingoff", ... as the XML names them; "unknown" otherwise.
const char* FlyingStateName(int32_t state);

// ardrone3.PilotingState.NavigateHomeStateChanged
enum NavigateHomeState : int32_t {
  kHomeAvailable = 0,
  kHomeInProgress = 1,
  kHomeUnavailable = 2,
  kHomePending = 3
};
enum NavigateHomeReason : int32_t {
  kReasonUserRequest = 0,
  kReasonConnectionLost = 1,
  kReasonLowBattery = 2,
  kReasonFinished = 3,
  kReasonStopped = 4,
  kReasonDisabled = 5,
  kReasonEnabled = 6
};
// ardrone3.PilotingEvent.moveByEnd.error
enum MoveByError : int32_t {
  kMoveOk = 0,
  kMoveUnknown = 1,
  kMoveBusy = 2,
  kMoveNotAvailable = 3,
  kMoveInterrupted = 4
};
// camera.photo_result
enum PhotoResult : int32_t {
  kTakingPhoto = 0,
  kPhotoTaken = 1,
  kPhotoSaved = 2,
  kPhotoErrorNoStorage = 3,
  kPhotoErrorBadState = 4,
  kPhotoError = 5
};
// skyctrl.CoPilotingState.pilotingSource.source: who pilots the drone when
// a SkyController is in the loop. By default its own sticks; a controller
// (doac) flies only while the source is kPilotingController.
enum PilotingSourceKind : int32_t { kPilotingSkyController = 0, kPilotingController = 1 };

// gimbal.frame_of_reference
enum FrameOfReference : int32_t { kFrameNone = 0, kFrameRelative = 1, kFrameAbsolute = 2 };

// Latitude / longitude of PositionChanged when the drone has no GPS fix.
constexpr double kPositionUnknown = 500.0;

// Levels the IMU trim (node-bebop sends it on connect).
struct FlatTrim {
  static constexpr CommandKey kKey{1, 0, 0};
  static constexpr const char* kName = "ardrone3.Piloting.FlatTrim";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  template <class S, class F>
  static void Fields(S&, F&&) {}
};

// Takes off when landed; FlyingStateChanged follows.
struct TakeOff {
  static constexpr CommandKey kKey{1, 0, 1};
  static constexpr const char* kName = "ardrone3.Piloting.TakeOff";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  template <class S, class F>
  static void Fields(S&, F&&) {}
};

// Piloting command, streamed. roll/pitch: signed percent of the max tilt (taken only when
// flag is 1; +pitch flies forward, +roll right); yaw: percent of the max rotation speed
// (+ clockwise); gaz: percent of the max vertical speed (+ up). timestampAndSeqNum: ms in
// the low 24 bits, a sequence number in the high 8.
struct Pcmd {
  static constexpr CommandKey kKey{1, 0, 2};
  static constexpr const char* kName = "ardrone3.Piloting.PCMD";
  static constexpr uint8_t kBuffer = kBufferC2dNonAck;
  uint8_t flag = 0;
  int8_t roll = 0;
  int8_t pitch = 0;
  int8_t yaw = 0;
  int8_t gaz = 0;
  uint32_t timestamp_and_seq = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("flag", s.flag);
    f("roll", s.roll);
    f("pitch", s.pitch);
    f("yaw", s.yaw);
    f("gaz", s.gaz);
    f("timestampAndSeqNum", s.timestamp_and_seq);
  }
};

// Lands; positive gaz during the landing cancels it.
struct Landing {
  static constexpr CommandKey kKey{1, 0, 3};
  static constexpr const char* kName = "ardrone3.Piloting.Landing";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  template <class S, class F>
  static void Fields(S&, F&&) {}
};

// Cuts the motors at once (the drone falls).
struct Emergency {
  static constexpr CommandKey kKey{1, 0, 4};
  static constexpr const char* kName = "ardrone3.Piloting.Emergency";
  static constexpr uint8_t kBuffer = kBufferC2dEmergency;
  template <class S, class F>
  static void Fields(S&, F&&) {}
};

// 1 starts return-to-home, 0 stops it.
struct NavigateHome {
  static constexpr CommandKey kKey{1, 0, 5};
  static constexpr const char* kName = "ardrone3.Piloting.NavigateHome";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  uint8_t start = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("start", s.start);
  }
};

// Relative move in the horizontal body frame (m: front, right, down) and a heading
// change (rad); moveByEnd reports the outcome.
struct MoveBy {
  static constexpr CommandKey kKey{1, 0, 7};
  static constexpr const char* kName = "ardrone3.Piloting.moveBy";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  float dx = 0;
  float dy = 0;
  float dz = 0;
  float dpsi = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("dX", s.dx);
    f("dY", s.dy);
    f("dZ", s.dz);
    f("dPsi", s.dpsi);
  }
};

// Max pitch/roll in degrees; MaxTiltChanged answers.
struct SetMaxTilt {
  static constexpr CommandKey kKey{1, 2, 1};
  static constexpr const char* kName = "ardrone3.PilotingSettings.MaxTilt";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  float current = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("current", s.current);
  }
};

// Max vertical speed in m/s.
struct SetMaxVerticalSpeed {
  static constexpr CommandKey kKey{1, 11, 0};
  static constexpr const char* kName = "ardrone3.SpeedSettings.MaxVerticalSpeed";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  float current = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("current", s.current);
  }
};

// Max yaw rotation speed in degrees/s.
struct SetMaxRotationSpeed {
  static constexpr CommandKey kKey{1, 11, 1};
  static constexpr const char* kName = "ardrone3.SpeedSettings.MaxRotationSpeed";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  float current = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("current", s.current);
  }
};

// Asks for every setting; AllSettingsChanged ends the answer.
struct AllSettings {
  static constexpr CommandKey kKey{0, 2, 0};
  static constexpr const char* kName = "common.Settings.AllSettings";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  template <class S, class F>
  static void Fields(S&, F&&) {}
};

// Asks for every state; AllStatesChanged ends the answer.
struct AllStates {
  static constexpr CommandKey kKey{0, 4, 0};
  static constexpr const char* kName = "common.Common.AllStates";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  template <class S, class F>
  static void Fields(S&, F&&) {}
};

// Takes a photo with camera `cam_id` (0: main); photo_progress follows.
struct TakePhoto {
  static constexpr CommandKey kKey{143, 0, 39};
  static constexpr const char* kName = "camera.take_photo";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  uint8_t cam_id = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("cam_id", s.cam_id);
  }
};

// Asks the SkyController to let the controller pilot (kPilotingController) or
// to give its own sticks the drone back (kPilotingSkyController);
// PilotingSourceChanged answers.
struct SetPilotingSource {
  static constexpr CommandKey kKey{4, 20, 0};
  static constexpr const char* kName = "skyctrl.CoPiloting.setPilotingSource";
  static constexpr uint8_t kBuffer = kBufferC2dAck;
  int32_t source = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("source", s.source);
  }
};

// Ends the answer to AllSettings.
struct AllSettingsChanged {
  static constexpr CommandKey kKey{0, 3, 0};
  static constexpr const char* kName = "common.SettingsState.AllSettingsChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  template <class S, class F>
  static void Fields(S&, F&&) {}
};

// Ends the answer to AllStates.
struct AllStatesChanged {
  static constexpr CommandKey kKey{0, 5, 0};
  static constexpr const char* kName = "common.CommonState.AllStatesChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  template <class S, class F>
  static void Fields(S&, F&&) {}
};

// Battery charge, percent.
struct BatteryStateChanged {
  static constexpr CommandKey kKey{0, 5, 1};
  static constexpr const char* kName = "common.CommonState.BatteryStateChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  uint8_t percent = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("percent", s.percent);
  }
};

// Flying state (FlyingState below).
struct FlyingStateChanged {
  static constexpr CommandKey kKey{1, 4, 1};
  static constexpr const char* kName = "ardrone3.PilotingState.FlyingStateChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  int32_t state = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("state", s.state);
  }
};

// Return-to-home state and why it changed.
struct NavigateHomeStateChanged {
  static constexpr CommandKey kKey{1, 4, 3};
  static constexpr const char* kName = "ardrone3.PilotingState.NavigateHomeStateChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  int32_t state = 0;
  int32_t reason = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("state", s.state);
    f("reason", s.reason);
  }
};

// GPS position, degrees (500 when unknown) and metres above sea level.
struct PositionChanged {
  static constexpr CommandKey kKey{1, 4, 4};
  static constexpr const char* kName = "ardrone3.PilotingState.PositionChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  double latitude = 0;
  double longitude = 0;
  double altitude = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("latitude", s.latitude);
    f("longitude", s.longitude);
    f("altitude", s.altitude);
  }
};

// Velocity in NED, m/s (x north, y east, z down).
struct SpeedChanged {
  static constexpr CommandKey kKey{1, 4, 5};
  static constexpr const char* kName = "ardrone3.PilotingState.SpeedChanged";
  static constexpr uint8_t kBuffer = kBufferD2cNavdata;
  float speed_x = 0;
  float speed_y = 0;
  float speed_z = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("speedX", s.speed_x);
    f("speedY", s.speed_y);
    f("speedZ", s.speed_z);
  }
};

// Attitude in radians; yaw is the heading (-pi..pi, clockwise from north).
struct AttitudeChanged {
  static constexpr CommandKey kKey{1, 4, 6};
  static constexpr const char* kName = "ardrone3.PilotingState.AttitudeChanged";
  static constexpr uint8_t kBuffer = kBufferD2cNavdata;
  float roll = 0;
  float pitch = 0;
  float yaw = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("roll", s.roll);
    f("pitch", s.pitch);
    f("yaw", s.yaw);
  }
};

// Altitude above the take-off point, m.
struct AltitudeChanged {
  static constexpr CommandKey kKey{1, 4, 8};
  static constexpr const char* kName = "ardrone3.PilotingState.AltitudeChanged";
  static constexpr uint8_t kBuffer = kBufferD2cNavdata;
  double altitude = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("altitude", s.altitude);
  }
};

// What a moveBy achieved and why it stopped (MoveByError).
struct MoveByEnd {
  static constexpr CommandKey kKey{1, 34, 0};
  static constexpr const char* kName = "ardrone3.PilotingEvent.moveByEnd";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  float dx = 0;
  float dy = 0;
  float dz = 0;
  float dpsi = 0;
  int32_t error = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("dX", s.dx);
    f("dY", s.dy);
    f("dZ", s.dz);
    f("dPsi", s.dpsi);
    f("error", s.error);
  }
};

// Max pitch/roll setting and its bounds, degrees.
struct MaxTiltChanged {
  static constexpr CommandKey kKey{1, 6, 1};
  static constexpr const char* kName = "ardrone3.PilotingSettingsState.MaxTiltChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  float current = 0;
  float min = 0;
  float max = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("current", s.current);
    f("min", s.min);
    f("max", s.max);
  }
};

// Max vertical speed setting and its bounds, m/s.
struct MaxVerticalSpeedChanged {
  static constexpr CommandKey kKey{1, 12, 0};
  static constexpr const char* kName = "ardrone3.SpeedSettingsState.MaxVerticalSpeedChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  float current = 0;
  float min = 0;
  float max = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("current", s.current);
    f("min", s.min);
    f("max", s.max);
  }
};

// Max yaw rotation speed setting and its bounds, degrees/s.
struct MaxRotationSpeedChanged {
  static constexpr CommandKey kKey{1, 12, 1};
  static constexpr const char* kName = "ardrone3.SpeedSettingsState.MaxRotationSpeedChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  float current = 0;
  float min = 0;
  float max = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("current", s.current);
    f("min", s.min);
    f("max", s.max);
  }
};

// The home (return-to-home and take-off) position.
struct HomeChanged {
  static constexpr CommandKey kKey{1, 24, 0};
  static constexpr const char* kName = "ardrone3.GPSSettingsState.HomeChanged";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  double latitude = 0;
  double longitude = 0;
  double altitude = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("latitude", s.latitude);
    f("longitude", s.longitude);
    f("altitude", s.altitude);
  }
};

// Gimbal attitude in degrees, relative to the airframe and absolute (NED); pitch 0 is the
// horizon, negative looks down.
struct GimbalAttitude {
  static constexpr CommandKey kKey{148, 0, 6};
  static constexpr const char* kName = "gimbal.attitude";
  static constexpr uint8_t kBuffer = kBufferD2cNavdata;
  uint8_t gimbal_id = 0;
  int32_t yaw_frame_of_reference = 0;
  int32_t pitch_frame_of_reference = 0;
  int32_t roll_frame_of_reference = 0;
  float yaw_relative = 0;
  float pitch_relative = 0;
  float roll_relative = 0;
  float yaw_absolute = 0;
  float pitch_absolute = 0;
  float roll_absolute = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("gimbal_id", s.gimbal_id);
    f("yaw_frame_of_reference", s.yaw_frame_of_reference);
    f("pitch_frame_of_reference", s.pitch_frame_of_reference);
    f("roll_frame_of_reference", s.roll_frame_of_reference);
    f("yaw_relative", s.yaw_relative);
    f("pitch_relative", s.pitch_relative);
    f("roll_relative", s.roll_relative);
    f("yaw_absolute", s.yaw_absolute);
    f("pitch_absolute", s.pitch_absolute);
    f("roll_absolute", s.roll_absolute);
  }
};

// Who pilots the drone (PilotingSourceKind), from the SkyController: on a
// setPilotingSource, and when its pilot takes the sticks back.
struct PilotingSourceChanged {
  static constexpr CommandKey kKey{4, 21, 0};
  static constexpr const char* kName = "skyctrl.CoPilotingState.pilotingSource";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  int32_t source = 0;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("source", s.source);
  }
};

// Progress of take_photo (PhotoResult).
struct PhotoProgress {
  static constexpr CommandKey kKey{143, 0, 40};
  static constexpr const char* kName = "camera.photo_progress";
  static constexpr uint8_t kBuffer = kBufferD2cEvent;
  uint8_t cam_id = 0;
  int32_t result = 0;
  uint8_t photo_count = 0;
  std::string media_id;
  template <class S, class F>
  static void Fields(S& s, F&& f) {
    f("cam_id", s.cam_id);
    f("result", s.result);
    f("photo_count", s.photo_count);
    f("media_id", s.media_id);
  }
};

using Message =
    std::variant<FlatTrim, TakeOff, Pcmd, Landing, Emergency, NavigateHome, MoveBy, SetMaxTilt,
                 SetMaxVerticalSpeed, SetMaxRotationSpeed, AllSettings, AllStates, TakePhoto,
                 AllSettingsChanged, AllStatesChanged, BatteryStateChanged, FlyingStateChanged,
                 NavigateHomeStateChanged, PositionChanged, SpeedChanged, AttitudeChanged,
                 AltitudeChanged, MoveByEnd, MaxTiltChanged, MaxVerticalSpeedChanged,
                 MaxRotationSpeedChanged, HomeChanged, GimbalAttitude, PhotoProgress,
                 SetPilotingSource, PilotingSourceChanged>;

enum class DecodeStatus {
  kOk,
  kUnknown,    // a well-formed command doac does not know: skip it
  kMalformed,  // a known command whose arguments do not fit its payload
};

// Header + arguments of `m`: the payload of one data frame.
std::vector<uint8_t> EncodeCommand(const Message& m);
// Decodes one data-frame payload. The arguments must fill the payload
// exactly. Never throws.
DecodeStatus DecodeCommand(const std::vector<uint8_t>& payload, Message* out);

CommandKey MessageKey(const Message& m);
const char* MessageName(const Message& m);
// The buffer the sender of `m` uses (kBufferC2dAck, kBufferD2cNavdata, ...).
uint8_t MessageBuffer(const Message& m);

// Every message doac knows: key and XML name (for tables and tests).
struct MessageInfo {
  CommandKey key;
  const char* name;
  uint8_t buffer;
};
std::vector<MessageInfo> KnownMessages();

// One of every message with distinctive argument values (interop tests,
// fuzz seeds).
std::vector<Message> SampleMessages();

}  // namespace doac::arsdk

#endif  // DOAC_ARSDK_MESSAGES_H_
