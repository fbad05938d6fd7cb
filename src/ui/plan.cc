#include "ui/plan.h"

#include <cmath>

namespace doac::ui {
namespace {
constexpr double kEarthRadiusM = 6371008.8;
}  // namespace

std::optional<PlanPoint> PlanFrame::Locate(const Telemetry& t) {
  const double rad = M_PI / 180.0;
  const bool gps = t.has_gps && std::isfinite(t.lat_deg) && std::isfinite(t.lon_deg);
  const bool local = t.has_local && std::isfinite(t.north_m) && std::isfinite(t.east_m);
  if (gps && local && !local_origin_) {
    // The GPS point of local (0, 0): both kinds of position share one frame.
    local_origin_ = has_origin_ = true;
    lat0_ = t.lat_deg - t.north_m / kEarthRadiusM / rad;
    lon0_ = t.lon_deg - t.east_m / (kEarthRadiusM * std::cos(t.lat_deg * rad)) / rad;
  }
  if (local) return PlanPoint{t.north_m, t.east_m};
  if (!gps) return std::nullopt;
  if (!has_origin_) {
    has_origin_ = true;
    lat0_ = t.lat_deg;
    lon0_ = t.lon_deg;
  }
  return LocateGps(t.lat_deg, t.lon_deg);
}

std::optional<PlanPoint> PlanFrame::LocateGps(double lat_deg, double lon_deg) const {
  if (!has_origin_ || !std::isfinite(lat_deg) || !std::isfinite(lon_deg)) return std::nullopt;
  const double rad = M_PI / 180.0;
  return PlanPoint{(lat_deg - lat0_) * rad * kEarthRadiusM,
                   (lon_deg - lon0_) * rad * kEarthRadiusM * std::cos(lat0_ * rad)};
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
