#include "simlink/arsdk_plant.h"

#include <chrono>
#include <thread>

#include "core/error.h"

namespace doac {

ArsdkPlant::ArsdkPlant(const sim::WorldConfig& cfg, uint64_t seed, const ArsdkPlantConfig& pc)
    : world_(cfg, seed), cfg_(pc) {
  SimAnafiConfig dc = pc.drone;
  dc.bind_host = "127.0.0.1";
  dc.discovery_port = pc.discovery_port;
  dc.c2d_port = 0;
  dc.start_on_ground = false;  // handed over hovering at the start altitude, as SitlPlant
  drone_ = std::make_unique<SimAnafi>(&world_, dc);
  SimAnafi* d = drone_.get();
  // Commands that wait for the drone's answer (the connection and hand-over
  // here; land, return and re-engage in mid-mission) run with the drone
  // answering in real time while the world stands still (Step(0) moves
  // nothing and draws no random number), so the mission starts from the
  // world the in-process simulator starts from and a failsafe is answered.
  auto serve = [d](const std::function<VehicleResult()>& f) {
    return WhileServing(
        [d] {
          d->Step(0);
          d->Service(5);
        },
        f);
  };
  std::string why;
  const VehicleResult ok = serve([&] {
    try {
      anafi_ = std::make_unique<AnafiVehicle>("127.0.0.1", d->discovery_port(), pc.vehicle,
                                              [d] { return d->now(); });
      if (anafi_->Takeoff(cfg.drone.start_alt_m)) return VehicleResult::Ok();
    } catch (const Error& e) {
      why = e.what();
    }
    return VehicleResult::Fail(VehicleResult::kDenied, why);
  });
  if (!ok) {
    anafi_.reset();
    throw Error("arsdk: the simulated Anafi did not hand over control" +
                (why.empty() ? std::string() : ": " + why));
  }
  vehicle_ = std::make_unique<LockstepVehicle>(
      anafi_.get(), [d] { return d->pcmd_received(); }, serve);
  next_wall_ = MonotonicSeconds();
}

ArsdkPlant::~ArsdkPlant() {
  // The vehicle's threads stop before the drone and the world go.
  vehicle_.reset();
  anafi_.reset();
}

Vehicle& ArsdkPlant::vehicle() { return *vehicle_; }

void ArsdkPlant::Advance(double dt) {
  uint64_t before = 0;
  if (vehicle_->TakePending(&before)) {
    for (int i = 0; i < 20 && drone_->pcmd_received() == before; ++i) drone_->Service(5);
  } else {
    drone_->Service(0);
  }
  if (cfg_.before_step) cfg_.before_step(drone_.get(), world_.t());
  drone_->Step(dt);
  for (int i = 0; i < 500 && anafi_->datagrams_received() < drone_->datagrams_sent(); ++i) {
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  if (cfg_.realtime) {
    next_wall_ += dt;
    const double wait = next_wall_ - MonotonicSeconds();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
}

void ArsdkPlant::Finish() {
  anafi_->Hover();
  drone_->Service(5);
}

ArsdkLinkStats ArsdkPlant::Stats() const {
  ArsdkLinkStats s;
  const arsdk::EndpointStats a = anafi_->link_stats(), b = drone_->link_stats();
  s.pcmd_sent = anafi_->pcmd_sent();
  s.pcmd_received = drone_->pcmd_received();
  s.pcmd_saturated = anafi_->pcmd_saturated();
  s.events_received = a.messages_in;
  s.retransmits = a.retransmits + b.retransmits;
  s.given_up = a.given_up + b.given_up;
  s.unknown = a.unknown_commands + b.unknown_commands;
  s.photos = drone_->photos();
  s.final_state = arsdk::FlyingStateName(drone_->flying_state());
  return s;
}

}  // namespace doac
