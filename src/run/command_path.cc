#include "run/command_path.h"

#include <cmath>

#include "mission/range_estimate.h"

namespace doac {

CommandPathConfig CommandPathFromConfig(const Json& config) {
  CommandPathConfig c;
  c.safety = SafetyFromConfig(config);
  c.camera = CameraFromConfig(config);
  c.species = SpeciesSelector::FromConfig(config);
  return c;
}

CommandPath::CommandPath(CommandPathConfig cfg) : cfg_(std::move(cfg)), limiter_(cfg_.safety) {}

void CommandPath::EstimateRanges(const FrameInput& frame, const Telemetry& current,
                                 SafetyInputs* in) const {
  const double f = FrameFocalPx(cfg_.camera, frame.width);
  const std::optional<Telemetry> tel = frame.telemetry ? frame.telemetry : current;
  for (const Detection& d : frame.detections) {
    const double r = EstimateRange(d.box, cfg_.species.ForClass(d.cls), f, frame.height, tel);
    if (!std::isfinite(r)) continue;  // an empty box says nothing
    in->animal_range_m.push_back(r);
    in->animal_bearing_rad.push_back(BearingRad(d.box, frame.width, f));
  }
}

SafetyResult CommandPath::Guard(const Command& desired, const GuardInputs& g,
                                Vehicle* vehicle) const {
  SafetyInputs in;
  in.now_s = g.now_s;
  in.telemetry = g.telemetry;
  in.last_perception_s = g.last_perception_s;
  in.last_heartbeat_s = g.last_heartbeat_s;
  in.abort = g.abort;
  if (g.frame) EstimateRanges(*g.frame, g.telemetry, &in);
  const SafetyResult r = limiter_.Filter(desired, in);
  if (vehicle) vehicle->SendVelocity(r.cmd);
  return r;
}

}  // namespace doac
