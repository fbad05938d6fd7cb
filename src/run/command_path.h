// The command path every mission command takes, in replay-free missions
// (simulation, SITL, live flight) alike:
//
//   controller -> range estimate -> SafetyLimiter -> vehicle
//
// The range estimate is the one a live drone can make: for each detection of
// the newest perceived frame, the camera-to-animal distance from its box
// size and the species' body size, or from altitude and gimbal pitch (the
// ray through the box's bottom meeting flat ground) when that is nearer
// (mission/range_estimate.h, the estimate the controllers use). It needs no
// ground truth, so the simulator's standoff record tests the code that flies.
// The distance is the 3-D one, which is what a standoff protects and what
// the simulator's ground truth judges; without altitude telemetry the box
// size alone still gives it.
#ifndef DOAC_RUN_COMMAND_PATH_H_
#define DOAC_RUN_COMMAND_PATH_H_

#include "core/config.h"
#include "core/types.h"
#include "mission/species.h"
#include "vehicle/safety.h"
#include "vehicle/vehicle.h"

namespace doac {

struct CommandPathConfig {
  SafetyConfig safety;
  CameraConfig camera;      // the camera the frames come from (focal length)
  SpeciesSelector species;  // body sizes by detector class
};
// Sections "safety", "camera", "species" and "mission" (species,
// class_names). Throws doac::Error for a bad setting.
CommandPathConfig CommandPathFromConfig(const Json& config);

// What the path knows at the moment of one command.
struct GuardInputs {
  double now_s = 0;                   // loop clock
  Telemetry telemetry;                // the vehicle's newest
  double last_perception_s = -1e9;    // loop clock of the newest perceived frame
  double last_heartbeat_s = -1e9;     // loop clock of the newest heartbeat
  bool abort = false;                 // operator abort
  const FrameInput* frame = nullptr;  // newest perceived frame: its detections are ranged
};

class CommandPath {
 public:
  explicit CommandPath(CommandPathConfig cfg);

  // Distance (m) and bearing from the nose (rad, clockwise +) of each
  // detection in `frame`, seen with the frame's own telemetry (else
  // `current`), appended to in->animal_range_m / animal_bearing_rad.
  void EstimateRanges(const FrameInput& frame, const Telemetry& current, SafetyInputs* in) const;

  // Ranges the newest frame, filters `desired` through the SafetyLimiter and
  // sends the result to `vehicle` (nothing is sent when it is null).
  SafetyResult Guard(const Command& desired, const GuardInputs& in, Vehicle* vehicle) const;

  const SafetyLimiter& limiter() const { return limiter_; }

 private:
  CommandPathConfig cfg_;
  SafetyLimiter limiter_;
};

}  // namespace doac

#endif  // DOAC_RUN_COMMAND_PATH_H_
