// The simulated mission's vehicle side through WildBridge: doac's production
// WildbridgeVehicle talks HTTP and TCP on loopback to a SimWildbridge (the
// simulator as the app on a DJI remote controller) flying the world, in
// lockstep like SitlPlant and ArsdkPlant (plant.h): each frame the stick
// request is answered before the world moves, and the telemetry line the
// step rebuilt reaches doac before the next frame.
#ifndef DOAC_SIMLINK_WILDBRIDGE_PLANT_H_
#define DOAC_SIMLINK_WILDBRIDGE_PLANT_H_

#include <cstdint>
#include <memory>
#include <string>

#include "simlink/lockstep_vehicle.h"
#include "simlink/plant.h"
#include "simlink/sim_wildbridge.h"
#include "vehicle/wildbridge_vehicle.h"

namespace doac {

struct WildbridgePlantConfig {
  bool realtime = false;            // pace frames at the camera rate
  SimWildbridgeConfig app;          // the simulated app (ports and bind host are set here)
  WildbridgeVehicleConfig vehicle;  // doac's side
};
// doac's side from the configuration's vehicle.wildbridge keys; the
// simulated aircraft flies the same stick scale. Throws doac::Error on a bad key.
WildbridgePlantConfig WildbridgePlantConfigFor(const Json& config, bool realtime = false);

// Link statistics of one WildBridge mission.
struct WildbridgeLinkStats {
  std::string build;              // the app build the probe found
  uint64_t sticks_sent = 0;       // by doac
  uint64_t sticks_received = 0;   // by the app
  uint64_t sticks_failed = 0;     // no answer
  uint64_t sticks_saturated = 0;  // an axis clamped at the stick limit
  uint64_t requests = 0;          // every HTTP request the app answered
  uint64_t lines_sent = 0;        // telemetry lines the app wrote
  uint64_t lines_received = 0;    // read by doac
  uint64_t lines_distinct = 0;    // of those, not a repeat of the one before
  uint64_t lines_refused = 0;     // not JSON, or over the cap
  std::string final_mode;         // the app's flight mode
};

class WildbridgePlant : public SimPlant {
 public:
  // Connects (probe, telemetry, virtual sticks on) with the app answering
  // while the world stands still; throws doac::Error when it will not.
  WildbridgePlant(const sim::WorldConfig& cfg, uint64_t seed, const WildbridgePlantConfig& pc);
  ~WildbridgePlant() override;
  const sim::World& world() const override { return world_; }
  Vehicle& vehicle() override;
  Telemetry ExposureTelemetry() override { return wb_->GetTelemetry(); }
  void Advance(double dt) override;
  void Finish() override;
  WildbridgeLinkStats Stats() const;

 private:
  sim::World world_;
  WildbridgePlantConfig cfg_;
  std::unique_ptr<SimWildbridge> app_;
  std::unique_ptr<WildbridgeVehicle> wb_;
  std::unique_ptr<LockstepVehicle> vehicle_;
  double next_wall_ = 0;
};

}  // namespace doac

#endif  // DOAC_SIMLINK_WILDBRIDGE_PLANT_H_
