// The simulated mission's vehicle side over ARSDK: doac's production
// AnafiVehicle talks UDP on loopback (after the TCP discovery handshake) to
// a SimAnafi flying the world, in lockstep like SitlPlant (plant.h): each
// frame the PCMD crosses the socket before the world moves, and the events
// the drone sends back reach doac before the next frame. Telemetry keeps the
// Anafi's own rates (navdata 5 Hz, GPS 1 Hz) and the gimbal comes over the
// link, so the mission sees what it would see in the field. A command that
// waits for the drone's answer (the hand-over, a failsafe's land or return,
// a re-engage) runs with the drone answering in real time while the world
// stands still, as in SitlPlant.
#ifndef DOAC_SIMLINK_ARSDK_PLANT_H_
#define DOAC_SIMLINK_ARSDK_PLANT_H_

#include <cstdint>
#include <functional>
#include <memory>

#include "simlink/lockstep_vehicle.h"
#include "simlink/plant.h"
#include "simlink/sim_anafi.h"
#include "vehicle/anafi_vehicle.h"

namespace doac {

struct ArsdkPlantConfig {
  int discovery_port = 0;      // on 127.0.0.1; 0 = any free
  bool realtime = false;       // pace frames at the camera rate
  SimAnafiConfig drone;        // the simulated Anafi (ports and bind host are set here)
  AnafiVehicleConfig vehicle;  // doac's side of the link
  // Called on the loop's thread before each world step with the drone and
  // the world's time (fault injection: simlink/chaos.h). Null: none.
  std::function<void(SimAnafi*, double)> before_step;
};

// Link statistics of one ARSDK mission.
struct ArsdkLinkStats {
  uint64_t pcmd_sent = 0;        // by doac
  uint64_t pcmd_received = 0;    // by the drone
  uint64_t pcmd_saturated = 0;   // PCMD with an axis clamped at 100 %
  uint64_t events_received = 0;  // ARSDK messages doac decoded
  uint64_t retransmits = 0;      // both ends
  uint64_t given_up = 0;         // both ends
  uint64_t unknown = 0;          // commands / events either end did not know
  int photos = 0;                // camera.take_photo seen by the drone
  std::string final_state;       // the drone's flying state
};

class ArsdkPlant : public SimPlant {
 public:
  // Connects (discovery, settings, states) with the drone serviced in real
  // time while the world stands still; throws doac::Error when the drone
  // does not answer or will not fly.
  ArsdkPlant(const sim::WorldConfig& cfg, uint64_t seed, const ArsdkPlantConfig& pc);
  ~ArsdkPlant() override;
  const sim::World& world() const override { return world_; }
  Vehicle& vehicle() override;
  Telemetry ExposureTelemetry() override { return anafi_->GetTelemetry(); }
  void Advance(double dt) override;
  void Finish() override;
  ArsdkLinkStats Stats() const;

 private:
  sim::World world_;
  ArsdkPlantConfig cfg_;
  std::unique_ptr<SimAnafi> drone_;
  std::unique_ptr<AnafiVehicle> anafi_;
  std::unique_ptr<LockstepVehicle> vehicle_;
  double next_wall_ = 0;
};

}  // namespace doac

#endif  // DOAC_SIMLINK_ARSDK_PLANT_H_
