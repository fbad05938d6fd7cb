#include <string>

#include "core/error.h"
#include "sim/scenario.h"
#include "vehicle/anafi_vehicle.h"
#include "vehicle/mavlink_vehicle.h"
#include "vehicle/sim_vehicle.h"
#include "vehicle/vehicle.h"

namespace doac {

std::unique_ptr<Vehicle> OpenVehicle(const std::string& url, const Json& config) {
  if (url == "sim") {
    const Json& sim = GetSection(config, "sim", "");
    const int seed = GetInt(sim, "seed", 1, "sim");
    return std::make_unique<SimVehicle>(sim::WorldConfigFromConfig(config),
                                        static_cast<uint64_t>(seed));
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
  throw Error("--vehicle " + url +
              ": expected sim, mavlink:udp://HOST:PORT, mavlink:udp://:PORT or anafi:HOST[:PORT]");
}

}  // namespace doac
