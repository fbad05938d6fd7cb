// The simulator behind doac's Vehicle: opened by name through the registry
// (the production vehicle library does not link it), and the in-process
// plant the mission loop flies in lockstep.
#include "simlink/sim_vehicle.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/scenario.h"
#include "simlink/plant.h"
#include "vehicle/vehicle_registry.h"

namespace doac {
namespace {

TEST(SimVehicle, OpenedByNameOnlyOnceRegistered) {
  EXPECT_THROW(OpenVehicle("sim", Json::object()), Error);
  RegisterSimVehicle();
  RegisterSimVehicle();  // idempotent
  std::unique_ptr<Vehicle> v = OpenVehicle("sim", Json::parse(R"({"sim":{"seed":3}})"));
  ASSERT_NE(v, nullptr);
  EXPECT_NEAR(v->GetTelemetry().alt_rel_m, 15.0, 0.5);  // sim.drone.start_alt_m
  EXPECT_TRUE(v->GetStatus().connected);
  // MAVLink URLs still go to the MAVLink backend (and bad ones still fail).
  EXPECT_THROW(OpenVehicle("mavlink:tcp://x:1", Json::object()), Error);
}

TEST(LocalPlant, FliesTheLastCommandOneFrameAtATime) {
  LocalPlant plant(sim::WorldConfigFromConfig(sim::LoadScenario("single")), 1);
  const double n0 = plant.world().drone().pos.x();
  Command c;
  c.forward = 2;
  plant.vehicle().SendVelocity(c);
  EXPECT_DOUBLE_EQ(plant.world().t(), 0);  // sending moves nothing
  for (int i = 0; i < 60; ++i) plant.Advance(1.0 / 30);
  EXPECT_NEAR(plant.world().t(), 2.0, 1e-9);
  EXPECT_GT(std::abs(plant.world().drone().pos.x() - n0) + std::abs(plant.world().drone().pos.y()),
            1.0);
  plant.vehicle().TriggerCamera();
  EXPECT_EQ(plant.camera_triggers(), 1);
  EXPECT_DOUBLE_EQ(plant.vehicle().Now(), plant.world().t());
  EXPECT_DOUBLE_EQ(plant.ExposureTelemetry().t, plant.world().t());
}

}  // namespace
}  // namespace doac
