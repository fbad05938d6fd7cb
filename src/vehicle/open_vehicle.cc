#include <map>
#include <mutex>
#include <string>

#include "core/error.h"
#include "vehicle/anafi_vehicle.h"
#include "vehicle/mavlink_vehicle.h"
#include "vehicle/vehicle.h"
#include "vehicle/vehicle_registry.h"
#include "vehicle/wildbridge_vehicle.h"

namespace doac {
namespace {

std::mutex& RegistryMutex() {
  static std::mutex mu;
  return mu;
}

std::map<std::string, VehicleFactory>& Registry() {
  static std::map<std::string, VehicleFactory> r;
  return r;
}

}  // namespace

void RegisterVehicleFactory(const std::string& url, VehicleFactory make) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry()[url] = std::move(make);
}

std::unique_ptr<Vehicle> OpenVehicle(const std::string& url, const Json& config) {
  VehicleFactory registered;
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    const auto it = Registry().find(url);
    if (it != Registry().end()) registered = it->second;
  }
  if (registered) return registered(config);
  if (url == "sim") {
    throw Error("--vehicle sim: this program was built without the simulator (src/simlink)");
  }
  const std::string prefix = "mavlink:";
  if (url.rfind(prefix, 0) == 0) {
    const std::string udp = url.substr(prefix.size());
    if (udp.rfind("udp://", 0) != 0) {
      throw Error("--vehicle " + url + ": only mavlink:udp://HOST:PORT or mavlink:udp://:PORT");
    }
    return std::make_unique<MavlinkVehicle>(udp, MavlinkVehicleFromConfig(config));
  }
  if (url.rfind("anafi:", 0) == 0) return OpenAnafiVehicle(url, config);
  if (url.rfind("wildbridge:", 0) == 0) return OpenWildbridgeVehicle(url, config);
  throw Error("--vehicle " + url +
              ": expected sim, mavlink:udp://HOST:PORT, mavlink:udp://:PORT, anafi:HOST[:PORT], "
              "wildbridge:HOST[:PORT] or wildbridge:auto");
}

}  // namespace doac
