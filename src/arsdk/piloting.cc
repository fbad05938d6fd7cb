#include "arsdk/piloting.h"

#include <algorithm>
#include <cmath>

namespace doac::arsdk {
namespace {

constexpr double kG = 9.80665;
constexpr double kDeg = M_PI / 180.0;

int8_t Percent(double ratio, bool* clamped) {
  const double p = std::round(100.0 * ratio);
  if (!std::isfinite(p)) {
    *clamped = true;
    return 0;
  }
  if (p > 100 || p < -100) *clamped = true;
  return static_cast<int8_t>(std::clamp(p, -100.0, 100.0));
}

}  // namespace

Pcmd PcmdFromCommand(const Command& c, const PilotingLimits& lim, double drag_per_s,
                     bool* saturated) {
  bool clamped = false;
  Pcmd p;
  const double tilt_max = lim.max_tilt_deg * kDeg;
  auto tilt_ratio = [&](double v) { return std::atan(drag_per_s * v / kG) / tilt_max; };
  p.pitch = Percent(tilt_ratio(c.forward), &clamped);
  p.roll = Percent(tilt_ratio(c.lateral), &clamped);
  p.gaz = Percent(-c.vertical / lim.max_vertical_mps, &clamped);  // gaz + climbs, NED + descends
  p.yaw = Percent(c.yaw_rate / (lim.max_rotation_dps * kDeg), &clamped);
  p.flag = (p.roll != 0 || p.pitch != 0) ? 1 : 0;
  if (saturated) *saturated = clamped;
  return p;
}

Command CommandFromPcmd(const Pcmd& p, const PilotingLimits& lim, double drag_per_s) {
  Command c;
  auto speed = [&](int8_t pct) {
    return kG * std::tan(pct / 100.0 * lim.max_tilt_deg * kDeg) / drag_per_s;
  };
  if (p.flag) {
    c.forward = static_cast<float>(speed(p.pitch));
    c.lateral = static_cast<float>(speed(p.roll));
  }
  c.vertical = static_cast<float>(-p.gaz / 100.0 * lim.max_vertical_mps);
  c.yaw_rate = static_cast<float>(p.yaw / 100.0 * lim.max_rotation_dps * kDeg);
  return c;
}

}  // namespace doac::arsdk
