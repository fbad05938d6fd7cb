// The vehicle side of a simulated mission: one sim::World and the Vehicle
// doac flies it through. The mission loop (run/mission_loop.h) sends every
// command to vehicle(); the simulated camera (run/sim_source.h) then calls
// Advance() to move the world one frame, so a mission runs in lockstep,
// faster than real time, with the same code in process and over MAVLink:
//
//   LocalPlant: the command goes straight into the world.
//   SitlPlant:  doac's production MavlinkVehicle talks UDP on loopback to a
//               SimAutopilot (PX4 or ArduPilot conventions) flying the world.
#ifndef DOAC_SIMLINK_PLANT_H_
#define DOAC_SIMLINK_PLANT_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/types.h"
#include "sim/world.h"
#include "simlink/lockstep_vehicle.h"
#include "simlink/sim_autopilot.h"
#include "vehicle/mavlink_vehicle.h"
#include "vehicle/vehicle.h"

namespace doac {

class SimPlant {
 public:
  virtual ~SimPlant() = default;
  virtual const sim::World& world() const = 0;
  // The vehicle doac commands; its clock (Now()) is sim time.
  virtual Vehicle& vehicle() = 0;
  // What the vehicle reports now, stamped on an exposure taken now.
  virtual Telemetry ExposureTelemetry() = 0;
  // Moves the world dt seconds, flying the newest command the vehicle got.
  virtual void Advance(double dt) = 0;
  // After the mission: lets the final hover reach the world.
  virtual void Finish() {}
};

// In process: the world flies what vehicle() was last sent.
class LocalPlant : public SimPlant {
 public:
  LocalPlant(const sim::WorldConfig& cfg, uint64_t seed);
  ~LocalPlant() override;
  const sim::World& world() const override { return world_; }
  Vehicle& vehicle() override;
  Telemetry ExposureTelemetry() override { return world_.GetTelemetry(); }
  void Advance(double dt) override;
  int camera_triggers() const;

 private:
  class WorldVehicle;
  sim::World world_;
  std::unique_ptr<WorldVehicle> vehicle_;
};

struct SitlPlantConfig {
  std::string autopilot = "px4";  // "px4" or "ardupilot"
  int port = 0;                   // autopilot's UDP port on 127.0.0.1; 0 = any free
  bool realtime = false;          // pace frames at the camera rate (for watching in a GCS)
  MavlinkVehicleConfig vehicle;   // doac's side of the link
  // Called on the loop's thread before each world step with the autopilot
  // and the world's time (fault injection: simlink/chaos.h). Null: none.
  std::function<void(SimAutopilot*, double)> before_step;
};

// The plant's link for a doac configuration: doac's side is the vehicle the
// configuration's `vehicle.*` keys describe. Throws doac::Error on a bad key.
SitlPlantConfig SitlPlantConfigFor(const Json& config, const std::string& autopilot, int port,
                                   bool realtime);

// The names of the watchdog flags among `flags_seen` (SafetyFlag bits):
// stale perception, lost link, abort, low battery; "|"-joined.
std::string HoverReasons(unsigned flags_seen);

// Link statistics of one SITL mission.
struct SitlLinkStats {
  uint64_t setpoints_sent = 0;      // by doac
  uint64_t setpoints_received = 0;  // by the autopilot
  uint64_t frames_received = 0;     // MAVLink frames doac decoded
  uint64_t bad_crc = 0;
  int camera_triggers = 0;    // MAV_CMD_IMAGE_START_CAPTURE / DIGICAM seen by the autopilot
  int hover_frames = 0;       // frames a watchdog held the drone (filled by the caller)
  std::string hover_reasons;  // SafetyFlag names behind those, "|"-joined (the caller)
  std::string final_mode;
};

// Over MAVLink. The constructor hands control over (mode, arm, climb to the
// world's start altitude) with the autopilot serviced in real time; throws
// doac::Error when the autopilot refuses.
class SitlPlant : public SimPlant {
 public:
  SitlPlant(const sim::WorldConfig& cfg, uint64_t seed, const SitlPlantConfig& pc);
  ~SitlPlant() override;
  const sim::World& world() const override { return world_; }
  Vehicle& vehicle() override;
  // Telemetry as it came over MAVLink. The autopilot does not report the
  // gimbal, so the camera's fixed mount angle comes from the configuration,
  // as an operator would set it.
  Telemetry ExposureTelemetry() override;
  // The setpoint crosses the socket before the world moves, and what the
  // autopilot says back reaches doac before the next frame.
  void Advance(double dt) override;
  void Finish() override;
  SitlLinkStats Stats() const;

 private:
  sim::World world_;
  SitlPlantConfig cfg_;
  std::unique_ptr<SimAutopilot> ap_;
  std::unique_ptr<MavlinkVehicle> mav_;
  std::unique_ptr<LockstepVehicle> vehicle_;
  double next_wall_ = 0;
};

}  // namespace doac

#endif  // DOAC_SIMLINK_PLANT_H_
