#include "simlink/plant.h"

#include <atomic>
#include <chrono>
#include <thread>

#include "core/error.h"
#include "vehicle/safety.h"

namespace doac {

// The world as a Vehicle: commands are stored and flown by Advance().
class LocalPlant::WorldVehicle : public Vehicle {
 public:
  explicit WorldVehicle(const sim::World* w) : world_(w) {}
  Telemetry GetTelemetry() override { return world_->GetTelemetry(); }
  VehicleStatus GetStatus() override {
    VehicleStatus s;
    s.connected = true;
    s.armed = true;
    s.in_control = mode_ == "SIM";
    s.streaming = streaming_;
    s.last_heartbeat_s = world_->t();
    s.mode = mode_;
    return s;
  }
  void SendVelocity(const Command& cmd) override {
    if (streaming_) cmd_ = cmd;
  }
  void TriggerCamera() override { ++triggers_; }
  VehicleResult StartOffboard() override {
    streaming_ = true;
    return VehicleResult::Ok();
  }
  VehicleResult StopOffboard() override {
    streaming_ = false;
    cmd_ = Command{};
    return VehicleResult::Ok();
  }
  VehicleResult Engage() override {  // starts airborne, in control
    mode_ = "SIM";
    return StartOffboard();
  }
  VehicleResult HoldPosition() override { return Switch("HOLD"); }
  VehicleResult Land() override { return Switch("LAND"); }
  VehicleResult ReturnToLaunch() override { return Switch("RTL"); }
  double Now() override { return world_->t(); }
  const Command& command() const { return cmd_; }
  int triggers() const { return triggers_; }

 private:
  VehicleResult Switch(const std::string& mode) {
    mode_ = mode;
    return StopOffboard();
  }
  const sim::World* world_;
  Command cmd_;
  bool streaming_ = true;
  std::string mode_ = "SIM";
  int triggers_ = 0;
};

LocalPlant::LocalPlant(const sim::WorldConfig& cfg, uint64_t seed)
    : world_(cfg, seed), vehicle_(std::make_unique<WorldVehicle>(&world_)) {}
LocalPlant::~LocalPlant() = default;
Vehicle& LocalPlant::vehicle() { return *vehicle_; }
void LocalPlant::Advance(double dt) { world_.Step(dt, vehicle_->command()); }
int LocalPlant::camera_triggers() const { return vehicle_->triggers(); }

SitlPlant::SitlPlant(const sim::WorldConfig& cfg, uint64_t seed, const SitlPlantConfig& pc)
    : world_(cfg, seed), cfg_(pc) {
  SimAutopilotConfig apc;
  apc.flavour = CheckFlavour(pc.autopilot);
  // Telemetry every frame (PX4 SITL streams local position at 30-50 Hz), so
  // each exposure is stamped with the state it was taken in, as in process.
  apc.telemetry_hz = 50;
  ap_ = std::make_unique<SimAutopilot>(&world_, "udp://:" + std::to_string(pc.port), apc);
  SimAutopilot* ap = ap_.get();
  mav_ = std::make_unique<MavlinkVehicle>("udp://127.0.0.1:" + std::to_string(ap->port()),
                                          pc.vehicle, [ap] { return ap->now(); });
  // A command that waits for an answer (hand-over, a failsafe's return or
  // land, a re-engage) runs with the autopilot answering in real time while
  // the world stands still (World::Step(0) changes nothing and draws no
  // random number): the mission then starts from the very world the
  // in-process simulator starts from, for the same seed, and a failsafe in
  // mid-mission is answered instead of timing out.
  auto serve = [ap](const std::function<VehicleResult()>& f) {
    return WhileServing(
        [ap] {
          ap->Step(0);  // sends what falls due now (heartbeat, telemetry)
          ap->Service(5);
        },
        f);
  };
  vehicle_ = std::make_unique<LockstepVehicle>(
      mav_.get(), [ap] { return ap->setpoints_received(); }, serve);
  const VehicleResult ok = serve([&] {
    return mav_->Takeoff(cfg.drone.start_alt_m) ? VehicleResult::Ok()
                                                : VehicleResult::Fail(VehicleResult::kDenied, "");
  });
  if (!ok) throw Error("sitl: the simulated " + pc.autopilot + " refused control");
  next_wall_ = MonotonicSeconds();
}

SitlPlant::~SitlPlant() {
  // The vehicle's threads stop before the autopilot and the world go.
  vehicle_.reset();
  mav_.reset();
}

Vehicle& SitlPlant::vehicle() { return *vehicle_; }

Telemetry SitlPlant::ExposureTelemetry() {
  Telemetry tel = mav_->GetTelemetry();
  tel.gimbal_pitch_deg = world_.config().drone.gimbal_pitch_deg;
  return tel;
}

void SitlPlant::Advance(double dt) {
  uint64_t before = 0;
  if (vehicle_->TakePending(&before)) {
    for (int i = 0; i < 20 && ap_->setpoints_received() == before; ++i) ap_->Service(5);
  } else {
    ap_->Service(0);
  }
  if (cfg_.before_step) cfg_.before_step(ap_.get(), world_.t());
  ap_->Step(dt);
  for (int i = 0; i < 500 && mav_->messages_received() < ap_->messages_sent(); ++i) {
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  if (cfg_.realtime) {
    next_wall_ += dt;
    const double wait = next_wall_ - MonotonicSeconds();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
}

void SitlPlant::Finish() {
  mav_->Hover();
  ap_->Service(5);
}

SitlLinkStats SitlPlant::Stats() const {
  SitlLinkStats ls;
  ls.setpoints_sent = mav_->setpoints_sent();
  ls.setpoints_received = ap_->setpoints_received();
  ls.frames_received = mav_->link().stats().frames;
  ls.bad_crc = mav_->link().stats().bad_crc;
  ls.camera_triggers = ap_->camera_triggers();
  ls.final_mode = ap_->mode();
  return ls;
}

SitlPlantConfig SitlPlantConfigFor(const Json& config, const std::string& autopilot, int port,
                                   bool realtime) {
  SitlPlantConfig pc;
  pc.autopilot = autopilot;
  pc.port = port;
  pc.realtime = realtime;
  pc.vehicle = MavlinkVehicleFromConfig(config);
  return pc;
}

std::string HoverReasons(unsigned flags_seen) {
  SafetyResult names;
  names.flags = flags_seen & (kStalePerception | kLinkLost | kAbort | kBatteryLow);
  return names.Describe();
}

}  // namespace doac
