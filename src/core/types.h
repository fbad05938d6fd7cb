// Core value types shared by every layer of doac. No torch, no OpenCV here.
#ifndef DOAC_CORE_TYPES_H_
#define DOAC_CORE_TYPES_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace doac {

// Axis-aligned box in image pixels, (x1, y1) top-left, (x2, y2) bottom-right.
struct Box {
  float x1 = 0, y1 = 0, x2 = 0, y2 = 0;

  float w() const { return x2 - x1; }
  float h() const { return y2 - y1; }
  float cx() const { return 0.5f * (x1 + x2); }
  float cy() const { return 0.5f * (y1 + y2); }
  float area() const { return w() > 0 && h() > 0 ? w() * h() : 0.f; }
  float min_side() const { return w() < h() ? w() : h(); }
  float max_side() const { return w() > h() ? w() : h(); }
  // The same box clipped to a width x height frame.
  Box Clipped(int width, int height) const;
};

// Area both boxes cover; 0 when they do not overlap.
float IntersectionArea(const Box& a, const Box& b);
// Intersection over union; 0 when either box is empty.
float IoU(const Box& a, const Box& b);

// The eight orientations of an animal as the camera sees it. The name is the
// flank the camera sees, which is also where the head points in the image.
// The numeric order is doac's canonical order, going around the animal; a
// model's own class order is always read from its metadata, never assumed.
enum class Pose : int {
  kFront = 0,
  kFrontLeft = 1,
  kLeft = 2,
  kBackLeft = 3,
  kBack = 4,
  kBackRight = 5,
  kRight = 6,
  kFrontRight = 7,
};
constexpr int kNumPoses = 8;

// Canonical name: "front", "front-left", "left", ... "front-right".
const char* PoseName(Pose p);
// Accepts canonical names, case-insensitive, with '-', '_' or ' ' as separator
// ("front_left", "Front Left"). Returns nullopt for anything else.
std::optional<Pose> ParsePose(const std::string& name);
// The pose seen in a horizontally mirrored image (left <-> right).
Pose MirrorPose(Pose p);
// True for left and right: the flank used for re-identification.
inline bool IsLateral(Pose p) { return p == Pose::kLeft || p == Pose::kRight; }
// All poses in canonical order.
const std::array<Pose, kNumPoses>& AllPoses();

// Probabilities over the 8 canonical poses, indexed by static_cast<int>(Pose).
using PoseProbs = std::array<float, kNumPoses>;
// The most probable pose (lowest index wins a tie).
Pose ArgMax(const PoseProbs& p);

// One detected animal in one frame.
struct Detection {
  Box box;
  float conf = 0;
  int cls = 0;                    // detector class id
  std::optional<PoseProbs> pose;  // absent when no pose model ran on it
  int track_id = -1;              // set by the tracker; -1 = untracked
};

// What the vehicle (or an SRT sidecar) says about itself. Fields a source does
// not provide stay NaN / false.
struct Telemetry {
  double t = 0;  // seconds since mission start
  bool has_gps = false;
  double lat_deg = 0, lon_deg = 0;
  // NaN = unknown (a value that failed a range check); records leave it out.
  double alt_abs_m = 0;  // above mean sea level
  double alt_rel_m = 0;  // above take-off / ground
  // Local NED position and velocity (m, m/s) where known.
  bool has_local = false;
  double north_m = 0, east_m = 0, down_m = 0;
  double vn = 0, ve = 0, vd = 0;
  double yaw_rad = 0;             // heading, 0 = north, clockwise positive
  double gimbal_pitch_deg = -90;  // camera pitch, 0 = horizon, -90 = nadir
  double battery_frac = 1.0;      // 0..1
  std::string utc;                // ISO-8601 time when the source knows it
};

// A body-frame velocity setpoint. forward: +x (nose), lateral: +y (right),
// vertical: +down (NED convention: positive descends), yaw_rate: clockwise
// positive. SI units (m/s, rad/s) except for the `paper` profile, whose
// values are the reference implementation's unitless commands.
struct Command {
  float forward = 0, lateral = 0, vertical = 0, yaw_rate = 0;
  bool IsZero() const { return forward == 0 && lateral == 0 && vertical == 0 && yaw_rate == 0; }
};

// One processed frame as the mission controller sees it.
struct FrameInput {
  int64_t frame_idx = 0;  // counted from 1
  double t = 0;           // seconds
  int width = 0, height = 0;
  std::vector<Detection> detections;
  std::optional<Telemetry> telemetry;
};

}  // namespace doac

#endif  // DOAC_CORE_TYPES_H_
