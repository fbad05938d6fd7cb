#include "simlink/sim_vehicle.h"

#include <chrono>
#include <cmath>

#include "sim/scenario.h"
#include "vehicle/vehicle_registry.h"

namespace doac {
namespace {
constexpr double kSetpointTimeoutS = 0.5;
}

SimVehicle::SimVehicle(const sim::WorldConfig& cfg, uint64_t seed, double rate_hz)
    : world_(cfg, seed) {
  thread_ = std::thread([this, rate_hz] { Loop(rate_hz); });
}

SimVehicle::~SimVehicle() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void SimVehicle::Loop(double rate_hz) {
  using namespace std::chrono;
  const double dt = 1.0 / rate_hz;
  auto next = steady_clock::now();
  while (!stop_) {
    next += duration_cast<steady_clock::duration>(duration<double>(dt));
    std::this_thread::sleep_until(next);
    std::lock_guard<std::mutex> lock(mu_);
    sim::DroneState& d = world_.mutable_drone();
    Command c;
    switch (mode_) {
      case Mode::kControl:
        if (world_.t() - cmd_t_ <= kSetpointTimeoutS) c = cmd_;
        break;
      case Mode::kHold:
        break;
      case Mode::kLand:
        c.vertical = 0.8f;
        break;
      case Mode::kRtl: {
        const double n = d.pos.x(), e = d.pos.y(), r = std::hypot(n, e);
        if (r < 1.0) {
          mode_ = Mode::kLand;
          break;
        }
        const double v = std::min(5.0, r), vn = -n / r * v, ve = -e / r * v;
        c.forward = static_cast<float>(vn * std::cos(d.yaw) + ve * std::sin(d.yaw));
        c.lateral = static_cast<float>(-vn * std::sin(d.yaw) + ve * std::cos(d.yaw));
        break;
      }
    }
    world_.Step(dt, c);  // the world keeps the airframe at least 0.5 m up
  }
}

Telemetry SimVehicle::GetTelemetry() {
  std::lock_guard<std::mutex> lock(mu_);
  return world_.GetTelemetry();
}

VehicleStatus SimVehicle::GetStatus() {
  std::lock_guard<std::mutex> lock(mu_);
  VehicleStatus s;
  s.connected = true;
  s.armed = world_.drone().altitude() > 0.05 || mode_ != Mode::kLand;
  s.in_control = mode_ == Mode::kControl;
  s.streaming = !stopped_;
  s.last_heartbeat_s = world_.t();
  s.mode = mode_ == Mode::kControl ? "SIM"
           : mode_ == Mode::kHold  ? "HOLD"
           : mode_ == Mode::kLand  ? "LAND"
                                   : "RTL";
  return s;
}

void SimVehicle::SendVelocity(const Command& cmd) {
  std::lock_guard<std::mutex> lock(mu_);
  if (stopped_) return;
  cmd_ = cmd;
  cmd_t_ = world_.t();
}

void SimVehicle::TriggerCamera() { ++triggers_; }

VehicleResult SimVehicle::StartOffboard() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = false;
  cmd_ = Command{};
  cmd_t_ = world_.t();
  return VehicleResult::Ok();
}

VehicleResult SimVehicle::StopOffboard() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = true;
  cmd_ = Command{};
  return VehicleResult::Ok();
}

VehicleResult SimVehicle::Engage() {
  StartOffboard();
  std::lock_guard<std::mutex> lock(mu_);
  mode_ = Mode::kControl;
  return VehicleResult::Ok();
}

VehicleResult SimVehicle::HoldPosition() {
  StopOffboard();
  std::lock_guard<std::mutex> lock(mu_);
  mode_ = Mode::kHold;
  return VehicleResult::Ok();
}

VehicleResult SimVehicle::Land() {
  StopOffboard();
  std::lock_guard<std::mutex> lock(mu_);
  mode_ = Mode::kLand;
  return VehicleResult::Ok();
}

VehicleResult SimVehicle::ReturnToLaunch() {
  StopOffboard();
  std::lock_guard<std::mutex> lock(mu_);
  mode_ = Mode::kRtl;
  return VehicleResult::Ok();
}

double SimVehicle::Now() {
  std::lock_guard<std::mutex> lock(mu_);
  return world_.t();
}

void RegisterSimVehicle() {
  RegisterVehicleFactory("sim", [](const Json& config) -> std::unique_ptr<Vehicle> {
    const Json& sim = GetSection(config, "sim", "");
    const int seed = GetInt(sim, "seed", 1, "sim");
    return std::make_unique<SimVehicle>(sim::WorldConfigFromConfig(config),
                                        static_cast<uint64_t>(seed));
  });
}

}  // namespace doac
