// The in-process simulated vehicle ("--vehicle sim"): a sim::World stepped
// in real time on a background thread, flying the newest setpoint. It keeps
// the same conventions as a real link (a setpoint older than
// `setpoint_timeout_s` becomes a hover) but never loses its "heartbeat".
#ifndef DOAC_SIMLINK_SIM_VEHICLE_H_
#define DOAC_SIMLINK_SIM_VEHICLE_H_

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "sim/world.h"
#include "vehicle/vehicle.h"

namespace doac {

class SimVehicle : public Vehicle {
 public:
  // Steps `cfg`'s world at `rate_hz` of wall time.
  SimVehicle(const sim::WorldConfig& cfg, uint64_t seed, double rate_hz = 50);
  ~SimVehicle() override;

  Telemetry GetTelemetry() override;
  VehicleStatus GetStatus() override;
  void SendVelocity(const Command& cmd) override;
  void TriggerCamera() override;
  VehicleResult StartOffboard() override;
  VehicleResult StopOffboard() override;
  VehicleResult Engage() override;
  VehicleResult HoldPosition() override;
  VehicleResult Land() override;
  VehicleResult ReturnToLaunch() override;
  double Now() override;  // sim time

  int camera_triggers() const { return triggers_; }

 private:
  enum class Mode { kControl, kHold, kLand, kRtl };
  void Loop(double rate_hz);

  std::mutex mu_;
  sim::World world_;
  Mode mode_ = Mode::kControl;
  bool stopped_ = false;  // StopOffboard: setpoints ignored until StartOffboard
  Command cmd_;
  double cmd_t_ = -1e9;
  std::atomic<int> triggers_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Registers SimVehicle as OpenVehicle("sim", config) (vehicle_registry.h):
// the world of `config` (sim section, seed sim.seed). Idempotent.
void RegisterSimVehicle();

}  // namespace doac

#endif  // DOAC_SIMLINK_SIM_VEHICLE_H_
