// A test double for flight-phase tests (test code only): a vehicle whose
// altitude follows the commanded vertical speed on an injected ManualClock,
// with knobs for the faults a test needs and counters for what was sent.
#ifndef DOAC_VEHICLE_FAKE_VEHICLE_TEST_H_
#define DOAC_VEHICLE_FAKE_VEHICLE_TEST_H_

#include <algorithm>
#include <functional>
#include <string>

#include "core/clock.h"
#include "vehicle/vehicle.h"

namespace doac {

class FakeVehicle : public Vehicle {
 public:
  explicit FakeVehicle(ManualClock* clock) : clock_(clock), t_(clock->Now()) {}

  Telemetry GetTelemetry() override {
    Advance();
    Telemetry t;
    t.has_gps = t.has_local = true;
    t.alt_rel_m = alt_;
    t.battery_frac = battery;
    return t;
  }
  VehicleStatus GetStatus() override {
    Advance();
    VehicleStatus s;
    s.connected = true;
    s.in_control = in_control_;
    s.streaming = streaming_;
    s.mode = mode_;
    s.last_heartbeat_s = heartbeat ? clock_->Now() : 0;
    return s;
  }
  void SendVelocity(const Command& c) override {
    Advance();
    if (!streaming_) return;
    cmd_ = c;
    ++setpoints;
    if (c.vertical < 0) {
      ++climb_setpoints;
      fastest_climb = std::max(fastest_climb, -static_cast<double>(c.vertical));
    }
    if (on_setpoint) on_setpoint(this);
  }
  VehicleResult StartOffboard() override {
    streaming_ = true;
    return VehicleResult::Ok();
  }
  VehicleResult StopOffboard() override {
    streaming_ = false;
    cmd_ = Command{};
    ++stops;
    return VehicleResult::Ok();
  }
  VehicleResult Engage() override {
    ++engages;
    if (!engage_result) return engage_result;
    StartOffboard();
    in_control_ = true;
    mode_ = "OFFBOARD";
    return VehicleResult::Ok();
  }
  VehicleResult BeginClimb(double alt_m) override {
    if (autopilot_climb) climb_to_ = alt_m;
    return VehicleResult::Ok();
  }
  bool AutopilotClimbs() override { return autopilot_climb; }
  VehicleResult HoldPosition() override {
    ++holds;
    climb_to_ = -1;
    StopOffboard();
    mode_ = "LOITER";
    return VehicleResult::Ok();
  }
  VehicleResult Land() override {
    ++lands;
    if (!land_result) return land_result;
    StopOffboard();
    mode_ = "LAND";
    in_control_ = false;
    return VehicleResult::Ok();
  }
  VehicleResult ReturnToLaunch() override {
    ++returns;
    if (!return_result) return return_result;
    StopOffboard();
    mode_ = "AUTO.RTL";
    in_control_ = false;
    return VehicleResult::Ok();
  }
  double Now() override { return clock_->Now(); }

  void SetAltitude(double m) { alt_ = m; }
  void PilotTakesOver() {
    in_control_ = false;
    mode_ = "POSCTL";
  }
  double alt() const { return alt_; }
  const Command& cmd() const { return cmd_; }
  bool streaming() const { return streaming_; }

  // Knobs and counters.
  bool stuck = false;  // motors that do not climb
  bool autopilot_climb = false;
  bool heartbeat = true;
  double battery = 0.9;
  VehicleResult engage_result, land_result, return_result;
  std::function<void(FakeVehicle*)> on_setpoint;
  int setpoints = 0, climb_setpoints = 0, engages = 0, stops = 0, holds = 0, lands = 0, returns = 0;
  double fastest_climb = 0;

 private:
  void Advance() {
    const double now = clock_->Now(), dt = now - t_;
    t_ = now;
    if (stuck) return;
    if (climb_to_ > 0) {  // the autopilot's own climb ignores setpoints
      alt_ = std::min(climb_to_, alt_ + 1.5 * dt);
      return;
    }
    if (streaming_ && in_control_) alt_ -= cmd_.vertical * dt;
  }

  ManualClock* clock_;
  double t_;
  double alt_ = 0;
  double climb_to_ = -1;
  bool streaming_ = false, in_control_ = false;
  std::string mode_ = "POSCTL";
  Command cmd_;
};

}  // namespace doac

#endif  // DOAC_VEHICLE_FAKE_VEHICLE_TEST_H_
