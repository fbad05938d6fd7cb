#include "simlink/wildbridge_plant.h"

#include <atomic>
#include <chrono>
#include <thread>

#include "core/error.h"

namespace doac {
namespace {

// Polls `done` every 100 us for up to `max_s` (a lockstep wait on another
// thread's progress; a late answer only slows the simulation).
template <class Pred>
void WaitBriefly(Pred done, double max_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_s);
  while (!done() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
}

}  // namespace

WildbridgePlantConfig WildbridgePlantConfigFor(const Json& config, bool realtime) {
  WildbridgePlantConfig pc;
  pc.realtime = realtime;
  pc.vehicle = WildbridgeVehicleFromConfig(config);
  pc.app.stick_scale = pc.vehicle.stick;
  return pc;
}

WildbridgePlant::WildbridgePlant(const sim::WorldConfig& cfg, uint64_t seed,
                                 const WildbridgePlantConfig& pc)
    : world_(cfg, seed), cfg_(pc) {
  SimWildbridgeConfig ac = pc.app;
  ac.bind_host = "127.0.0.1";
  ac.http_port = 0;
  ac.telemetry_port = 0;
  ac.discovery_port = -1;
  ac.start_on_ground = false;  // handed over hovering at the start altitude, as SitlPlant
  ac.push_on_update = true;
  app_ = std::make_unique<SimWildbridge>(&world_, ac);
  SimWildbridge* app = app_.get();
  // Commands that wait for telemetry run with the app's aircraft stepped by
  // 0 s (nothing moves, no random number drawn), so the mission starts from
  // the world the in-process simulator starts from.
  auto serve = [app](const std::function<VehicleResult()>& f) {
    return WhileServing(
        [app] {
          app->Step(0);
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        },
        f);
  };
  std::string why;
  VehicleResult ok = VehicleResult::Fail(VehicleResult::kDenied, "");
  try {
    wb_ = std::make_unique<WildbridgeVehicle>("127.0.0.1", app->http_port(), pc.vehicle,
                                              [app] { return app->now(); });
    ok = serve([&] { return wb_->Engage(); });
  } catch (const Error& e) {
    why = e.what();
  }
  if (!ok) {
    wb_.reset();
    if (why.empty()) why = ok.ToString();
    throw Error("wildbridge: the simulated app did not hand over control: " + why);
  }
  WildbridgeVehicle* v = wb_.get();
  vehicle_ = std::make_unique<LockstepVehicle>(
      v, [v] { return v->setpoints_delivered(); }, serve);
  next_wall_ = MonotonicSeconds();
}

WildbridgePlant::~WildbridgePlant() {
  // The vehicle's threads stop (with a last zero stick) before the app and the world go.
  vehicle_.reset();
  wb_.reset();
  app_.reset();
}

Vehicle& WildbridgePlant::vehicle() { return *vehicle_; }

void WildbridgePlant::Advance(double dt) {
  uint64_t before = 0;
  if (vehicle_->TakePending(&before)) {
    WaitBriefly([&] { return wb_->setpoints_delivered() > before; }, 0.1);
  }
  app_->Step(dt);
  const uint64_t built = app_->lines_built();
  WaitBriefly([&] { return app_->version_sent() >= built; }, 0.1);
  const uint64_t sent = app_->lines_sent();
  WaitBriefly([&] { return wb_->telemetry_stats().lines >= sent; }, 0.1);
  if (cfg_.realtime) {
    next_wall_ += dt;
    const double wait = next_wall_ - MonotonicSeconds();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
}

void WildbridgePlant::Finish() {
  wb_->Hover();
  const uint64_t before = app_->sticks_received();
  WaitBriefly([&] { return app_->sticks_received() > before; }, 0.2);
}

WildbridgeLinkStats WildbridgePlant::Stats() const {
  WildbridgeLinkStats s;
  const wildbridge::TelemetryStats t = wb_->telemetry_stats();
  s.build = wildbridge::AppBuildName(wb_->app().build);
  s.sticks_sent = wb_->sticks_sent();
  s.sticks_received = app_->sticks_received();
  s.sticks_failed = wb_->sticks_failed();
  s.sticks_saturated = wb_->sticks_saturated();
  s.requests = app_->requests();
  s.lines_sent = app_->lines_sent();
  s.lines_received = t.lines;
  s.lines_distinct = t.distinct;
  s.lines_refused = t.bad + t.too_long;
  s.final_mode = app_->flight_mode();
  return s;
}

}  // namespace doac
