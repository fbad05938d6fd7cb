// A Vehicle that forwards everything to the production vehicle of a
// simulated link and notes each setpoint it sends, so a lockstep plant
// (plant.h SitlPlant, arsdk_plant.h ArsdkPlant) can wait, before moving the
// world, until the simulated drone has received it.
#ifndef DOAC_SIMLINK_LOCKSTEP_VEHICLE_H_
#define DOAC_SIMLINK_LOCKSTEP_VEHICLE_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>

#include "vehicle/vehicle.h"

namespace doac {

// Runs `f` while another thread calls `service` over and over (a simulated
// drone answering in real time while the world stands still), and returns
// what `f` returns; what `f` throws is rethrown after the thread ends.
inline VehicleResult WhileServing(const std::function<void()>& service,
                                  const std::function<VehicleResult()>& f) {
  std::atomic<bool> stop{false};
  std::thread t([&] {
    while (!stop) service();
  });
  VehicleResult r;
  try {
    r = f();
  } catch (...) {
    stop = true;
    t.join();
    throw;
  }
  stop = true;
  t.join();
  return r;
}

class LockstepVehicle : public Vehicle {
 public:
  // `inner` must outlive this object; `received` counts the setpoints the
  // simulated drone has taken in so far.
  // `while_blocked`, when set, runs each command that waits for the
  // drone's answer (mode, arm, land, return, ...): a lockstep plant serves
  // its simulated drone meanwhile, so the answer comes although the world
  // stands still.
  using Blocking = std::function<VehicleResult(const std::function<VehicleResult()>&)>;
  LockstepVehicle(Vehicle* inner, std::function<uint64_t()> received, Blocking while_blocked = {})
      : inner_(inner), received_(std::move(received)), while_blocked_(std::move(while_blocked)) {}

  Telemetry GetTelemetry() override { return inner_->GetTelemetry(); }
  VehicleStatus GetStatus() override { return inner_->GetStatus(); }
  void SendVelocity(const Command& cmd) override {
    before_ = received_();
    sent_ = inner_->GetStatus().streaming;  // a stopped stream sends nothing to wait for
    inner_->SendVelocity(cmd);
  }
  void TriggerCamera() override { inner_->TriggerCamera(); }
  VehicleResult StartOffboard() override {
    return Blocked([this] { return inner_->StartOffboard(); });
  }
  VehicleResult StopOffboard() override {
    return Blocked([this] { return inner_->StopOffboard(); });
  }
  VehicleResult Engage() override {
    return Blocked([this] { return inner_->Engage(); });
  }
  VehicleResult BeginClimb(double alt_m) override {
    return Blocked([this, alt_m] { return inner_->BeginClimb(alt_m); });
  }
  bool AutopilotClimbs() override { return inner_->AutopilotClimbs(); }
  VehicleResult HoldPosition() override {
    return Blocked([this] { return inner_->HoldPosition(); });
  }
  VehicleResult Land() override {
    return Blocked([this] { return inner_->Land(); });
  }
  VehicleResult ReturnToLaunch() override {
    return Blocked([this] { return inner_->ReturnToLaunch(); });
  }
  double Now() override { return inner_->Now(); }

  // True once per sent setpoint, with the count the drone's must exceed.
  bool TakePending(uint64_t* before) {
    if (!sent_) return false;
    sent_ = false;
    *before = before_;
    return true;
  }

 private:
  VehicleResult Blocked(const std::function<VehicleResult()>& f) {
    return while_blocked_ ? while_blocked_(f) : f();
  }
  Vehicle* inner_;
  std::function<uint64_t()> received_;
  Blocking while_blocked_;
  uint64_t before_ = 0;
  bool sent_ = false;
};

}  // namespace doac

#endif  // DOAC_SIMLINK_LOCKSTEP_VEHICLE_H_
