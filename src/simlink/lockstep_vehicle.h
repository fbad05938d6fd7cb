// A Vehicle that forwards everything to the production vehicle of a
// simulated link and notes each setpoint it sends, so a lockstep plant
// (plant.h SitlPlant, arsdk_plant.h ArsdkPlant) can wait, before moving the
// world, until the simulated drone has received it.
#ifndef DOAC_SIMLINK_LOCKSTEP_VEHICLE_H_
#define DOAC_SIMLINK_LOCKSTEP_VEHICLE_H_

#include <cstdint>
#include <functional>

#include "vehicle/vehicle.h"

namespace doac {

class LockstepVehicle : public Vehicle {
 public:
  // `inner` must outlive this object; `received` counts the setpoints the
  // simulated drone has taken in so far.
  LockstepVehicle(Vehicle* inner, std::function<uint64_t()> received)
      : inner_(inner), received_(std::move(received)) {}

  Telemetry GetTelemetry() override { return inner_->GetTelemetry(); }
  VehicleStatus GetStatus() override { return inner_->GetStatus(); }
  void SendVelocity(const Command& cmd) override {
    before_ = received_();
    sent_ = inner_->GetStatus().streaming;  // a stopped stream sends nothing to wait for
    inner_->SendVelocity(cmd);
  }
  void TriggerCamera() override { inner_->TriggerCamera(); }
  VehicleResult StartOffboard() override { return inner_->StartOffboard(); }
  VehicleResult StopOffboard() override { return inner_->StopOffboard(); }
  VehicleResult Engage() override { return inner_->Engage(); }
  VehicleResult BeginClimb(double alt_m) override { return inner_->BeginClimb(alt_m); }
  bool AutopilotClimbs() override { return inner_->AutopilotClimbs(); }
  VehicleResult HoldPosition() override { return inner_->HoldPosition(); }
  VehicleResult Land() override { return inner_->Land(); }
  VehicleResult ReturnToLaunch() override { return inner_->ReturnToLaunch(); }
  double Now() override { return inner_->Now(); }

  // True once per sent setpoint, with the count the drone's must exceed.
  bool TakePending(uint64_t* before) {
    if (!sent_) return false;
    sent_ = false;
    *before = before_;
    return true;
  }

 private:
  Vehicle* inner_;
  std::function<uint64_t()> received_;
  uint64_t before_ = 0;
  bool sent_ = false;
};

}  // namespace doac

#endif  // DOAC_SIMLINK_LOCKSTEP_VEHICLE_H_
