#include "ui/plan.h"

#include <cmath>

namespace doac::ui {
namespace {
constexpr double kEarthRadiusM = 6371008.8;
}  // namespace

std::optional<PlanPoint> PlanFrame::Locate(const Telemetry& t) {
  if (t.has_local && std::isfinite(t.north_m) && std::isfinite(t.east_m)) {
    return PlanPoint{t.north_m, t.east_m};
  }
  if (!t.has_gps || !std::isfinite(t.lat_deg) || !std::isfinite(t.lon_deg)) return std::nullopt;
  if (!has_origin_) {
    has_origin_ = true;
    lat0_ = t.lat_deg;
    lon0_ = t.lon_deg;
  }
  const double rad = M_PI / 180.0;
  return PlanPoint{(t.lat_deg - lat0_) * rad * kEarthRadiusM,
                   (t.lon_deg - lon0_) * rad * kEarthRadiusM * std::cos(lat0_ * rad)};
}

std::optional<PlanPoint> TargetOnPlan(const PlanPoint& drone, double yaw_rad, double range_m,
                                      double bearing_rad) {
  if (!(range_m >= 0) || !std::isfinite(yaw_rad) || !std::isfinite(bearing_rad)) {
    return std::nullopt;
  }
  const double a = yaw_rad + bearing_rad;
  return PlanPoint{drone.n + range_m * std::cos(a), drone.e + range_m * std::sin(a)};
}

}  // namespace doac::ui
