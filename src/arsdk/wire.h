// ARSDK network framing (libARNetworkAL's wire format), as Parrot drones
// from the Bebop to the Anafi speak it over UDP:
//
//   byte 0      frame type (ack, data, low-latency data, data with ack)
//   byte 1      buffer id (which logical channel the frame belongs to)
//   byte 2      sequence number, counted per buffer, wrapping at 256
//   bytes 3..6  total frame size, header included, little-endian uint32
//   bytes 7..   payload
//
// One datagram may carry several frames back to back. The payload of a data
// frame is one command: project (u8), class (u8), command id (u16 LE), then
// the arguments, little-endian, as Parrot's XML definitions list them
// (arsdk-xml: xml/ardrone3.xml, xml/common.xml, ...). messages.h knows the
// commands doac uses; this layer knows only frames and argument encodings.
#ifndef DOAC_ARSDK_WIRE_H_
#define DOAC_ARSDK_WIRE_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace doac::arsdk {

enum FrameType : uint8_t {
  kFrameAck = 1,          // acknowledges one frame of buffer (id - 128)
  kFrameData = 2,         // best effort
  kFrameLowLatency = 3,   // best effort, video
  kFrameDataWithAck = 4,  // the peer answers with kFrameAck; retried until it does
};

// Buffer ids. c2d: controller to drone; d2c: drone to controller.
constexpr uint8_t kBufferPing = 0;  // either side pings, payload echoed on kBufferPong
constexpr uint8_t kBufferPong = 1;
constexpr uint8_t kBufferC2dNonAck = 10;     // PCMD and other streamed commands
constexpr uint8_t kBufferC2dAck = 11;        // commands that must arrive
constexpr uint8_t kBufferC2dEmergency = 12;  // Emergency: acknowledged, retried forever
constexpr uint8_t kBufferD2cVideo = 125;
constexpr uint8_t kBufferD2cEvent = 126;    // acknowledged events (states, settings)
constexpr uint8_t kBufferD2cNavdata = 127;  // streamed telemetry (attitude, speed, altitude)
constexpr uint8_t kAckBufferOffset = 128;   // an ack for buffer b travels on b + 128

constexpr size_t kHeaderSize = 7;
// Largest frame doac accepts (a UDP datagram cannot be larger).
constexpr size_t kMaxFrameSize = 65507;

struct Frame {
  uint8_t type = kFrameData;
  uint8_t buffer = 0;
  uint8_t seq = 0;
  std::vector<uint8_t> payload;
};

// Appends the frame's bytes (header + payload) to `out`.
void AppendFrame(const Frame& f, std::vector<uint8_t>* out);
std::vector<uint8_t> EncodeFrame(const Frame& f);

// What SplitDatagram saw, accumulated over calls.
struct SplitStats {
  uint64_t frames = 0;
  uint64_t bad_frames = 0;     // unknown type, size below the header or past the datagram
  uint64_t dropped_bytes = 0;  // bytes after a bad frame header (rest of that datagram)
};

// Cuts one datagram into frames. A frame with an impossible header ends the
// datagram: its bytes and everything after are counted and dropped (a size
// field cannot be trusted to find the next frame). Never throws.
std::vector<Frame> SplitDatagram(const uint8_t* data, size_t n, SplitStats* stats);

// The 4-byte header of a command payload.
struct CommandKey {
  uint8_t project = 0;
  uint8_t cls = 0;
  uint16_t id = 0;
  constexpr uint32_t packed() const {
    return static_cast<uint32_t>(project) << 24 | static_cast<uint32_t>(cls) << 16 | id;
  }
  constexpr bool operator==(const CommandKey& o) const { return packed() == o.packed(); }
};

// Little-endian argument writer for one command payload.
class ArgWriter {
 public:
  explicit ArgWriter(const CommandKey& key);
  void Put(uint8_t v) { bytes_.push_back(v); }
  void Put(int8_t v) { bytes_.push_back(static_cast<uint8_t>(v)); }
  void Put(uint16_t v) { PutLe(v, 2); }
  void Put(int16_t v) { PutLe(static_cast<uint16_t>(v), 2); }
  void Put(uint32_t v) { PutLe(v, 4); }
  void Put(int32_t v) { PutLe(static_cast<uint32_t>(v), 4); }  // also every enum
  void Put(uint64_t v) { PutLe(v, 8); }
  void Put(int64_t v) { PutLe(static_cast<uint64_t>(v), 8); }
  void Put(float v);
  void Put(double v);
  void Put(const std::string& v);  // UTF-8, NUL-terminated on the wire
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  void PutLe(uint64_t v, int n);
  std::vector<uint8_t> bytes_;
};

// Little-endian argument reader over one command payload (after its 4-byte
// header). Each Get returns false, and leaves the value alone, when the
// payload is too short (or a string has no terminating NUL).
class ArgReader {
 public:
  ArgReader(const uint8_t* data, size_t n) : p_(data), n_(n) {}
  bool Get(uint8_t* v);
  bool Get(int8_t* v);
  bool Get(uint16_t* v);
  bool Get(int16_t* v);
  bool Get(uint32_t* v);
  bool Get(int32_t* v);
  bool Get(uint64_t* v);
  bool Get(int64_t* v);
  bool Get(float* v);
  bool Get(double* v);
  bool Get(std::string* v);
  size_t remaining() const { return n_ - pos_; }

 private:
  bool GetLe(uint64_t* v, int n);
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
};

// Reads the command header of a data payload; false when shorter than 4 bytes.
bool ReadCommandKey(const std::vector<uint8_t>& payload, CommandKey* key);

}  // namespace doac::arsdk

#endif  // DOAC_ARSDK_WIRE_H_
