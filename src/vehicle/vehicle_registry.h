// Vehicle backends that live outside the vehicle library register here, so
// OpenVehicle (vehicle.h) opens them by name while the production vehicle
// library links none of them. The in-process simulator ("sim", src/simlink/)
// is one:
//
//   RegisterVehicleFactory("sim", [](const Json& config) { return ...; });
//   std::unique_ptr<Vehicle> v = OpenVehicle("sim", config);
#ifndef DOAC_VEHICLE_VEHICLE_REGISTRY_H_
#define DOAC_VEHICLE_VEHICLE_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>

#include "core/config.h"
#include "vehicle/vehicle.h"

namespace doac {

using VehicleFactory = std::function<std::unique_ptr<Vehicle>(const Json& config)>;

// Makes OpenVehicle(`url`, config) call `make`. Registering a URL again
// replaces its factory. Thread-safe.
void RegisterVehicleFactory(const std::string& url, VehicleFactory make);

}  // namespace doac

#endif  // DOAC_VEHICLE_VEHICLE_REGISTRY_H_
