#include "mission/ground_position.h"

#include <cmath>

#include "core/angles.h"
#include "core/error.h"
#include "mission/range_estimate.h"

namespace doac {
namespace {

constexpr double kEarthRadiusM = 6378137.0;  // WGS-84 equatorial, as the simulator uses

}  // namespace

PositionErrors PositionErrorsFromConfig(const Json& config) {
  const Json& s = GetSection(GetSection(config, "mission", ""), "position", "mission");
  const std::string w = "mission.position";
  PositionErrors e;
  auto num = [&](const char* k, double* v) {
    *v = GetNumber(s, k, *v, w);
    if (!(*v >= 0)) throw Error(w + "." + k + ": must not be negative");
  };
  num("gps_sigma_m", &e.gps_sigma_m);
  num("altitude_sigma_m", &e.altitude_sigma_m);
  num("pitch_sigma_deg", &e.pitch_sigma_deg);
  num("heading_sigma_deg", &e.heading_sigma_deg);
  num("box_bottom_sigma_frac", &e.box_bottom_sigma_frac);
  num("min_depression_deg", &e.min_depression_deg);
  return e;
}

bool RayToGround(double u, double v, int frame_w, int frame_h, const CameraConfig& camera,
                 double height_m, double yaw_rad, double pitch_deg, double min_depression_deg,
                 double* north_m, double* east_m) {
  if (!(height_m > 0) || !std::isfinite(pitch_deg) || !std::isfinite(yaw_rad)) return false;
  const double f = FrameFocalPx(camera, frame_w);
  const double th = pitch_deg * kDeg;
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  // Camera axes in NED: forward, right, image-down (= forward x right).
  const double fw[3] = {cy * std::cos(th), sy * std::cos(th), -std::sin(th)};
  const double rt[3] = {-sy, cy, 0};
  const double dn[3] = {fw[1] * rt[2] - fw[2] * rt[1], fw[2] * rt[0] - fw[0] * rt[2],
                        fw[0] * rt[1] - fw[1] * rt[0]};
  const double x = (u - 0.5 * frame_w) / f, y = (v - 0.5 * frame_h) / f;
  double ray[3];
  for (int i = 0; i < 3; ++i) ray[i] = fw[i] + x * rt[i] + y * dn[i];
  const double horiz = std::hypot(ray[0], ray[1]);
  if (std::atan2(ray[2], horiz) < min_depression_deg * kDeg) return false;
  const double k = height_m / ray[2];
  *north_m = k * ray[0];
  *east_m = k * ray[1];
  return true;
}

void OffsetLatLon(double lat_deg, double lon_deg, double north_m, double east_m, double* lat_out,
                  double* lon_out) {
  *lat_out = lat_deg + north_m / kEarthRadiusM / kDeg;
  *lon_out = lon_deg + east_m / (kEarthRadiusM * std::cos(lat_deg * kDeg)) / kDeg;
}

double LatLonDistanceM(double lat1_deg, double lon1_deg, double lat2_deg, double lon2_deg) {
  const double n = (lat2_deg - lat1_deg) * kDeg * kEarthRadiusM;
  const double e = (lon2_deg - lon1_deg) * kDeg * kEarthRadiusM * std::cos(lat1_deg * kDeg);
  return std::hypot(n, e);
}

std::optional<GroundFix> LocateOnGround(const Box& box, int frame_w, int frame_h,
                                        const CameraConfig& camera, const Telemetry& tel,
                                        const PositionErrors& err) {
  if (!tel.has_gps || !(tel.alt_rel_m > 0.5) || frame_w <= 0 || frame_h <= 0) return std::nullopt;
  const double u = box.cx(), v = box.y2;
  auto ground = [&](double uu, double vv, double h, double yaw, double pitch, double* n,
                    double* e) {
    return RayToGround(uu, vv, frame_w, frame_h, camera, h, yaw, pitch, err.min_depression_deg, n,
                       e);
  };
  GroundFix g;
  if (!ground(u, v, tel.alt_rel_m, tel.yaw_rad, tel.gimbal_pitch_deg, &g.north_m, &g.east_m)) {
    return std::nullopt;
  }
  g.range_m = std::hypot(g.north_m, g.east_m);
  OffsetLatLon(tel.lat_deg, tel.lon_deg, g.north_m, g.east_m, &g.lat_deg, &g.lon_deg);
  // Each input moved by its sigma, away from the camera (the far side is
  // the sensitive one); a perturbation that loses the ground counts as the
  // range itself.
  double var = err.gps_sigma_m * err.gps_sigma_m;
  auto add = [&](double uu, double vv, double h, double yaw, double pitch) {
    double n, e;
    const double d =
        ground(uu, vv, h, yaw, pitch, &n, &e) ? std::hypot(n - g.north_m, e - g.east_m) : g.range_m;
    var += d * d;
  };
  add(u, v, tel.alt_rel_m + err.altitude_sigma_m, tel.yaw_rad, tel.gimbal_pitch_deg);
  add(u, v, tel.alt_rel_m, tel.yaw_rad, tel.gimbal_pitch_deg + err.pitch_sigma_deg);
  add(u, v, tel.alt_rel_m, tel.yaw_rad + err.heading_sigma_deg * kDeg, tel.gimbal_pitch_deg);
  add(u, v - err.box_bottom_sigma_frac * box.h(), tel.alt_rel_m, tel.yaw_rad, tel.gimbal_pitch_deg);
  g.uncertainty_m = std::sqrt(var);
  return g;
}

}  // namespace doac
