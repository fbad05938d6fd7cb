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

Json RosterOnPlan(const Json& roster, const PlanFrame& frame) {
  Json out = Json::array();
  if (!roster.is_object() || !roster.contains("individuals") || !roster["individuals"].is_array()) {
    return out;
  }
  for (const Json& r : roster["individuals"]) {
    if (!r.is_object() || !r.contains("position") || !r["position"].is_object()) continue;
    const Json& p = r["position"];
    if (!p.contains("lat_deg") || !p["lat_deg"].is_number() || !p.contains("lon_deg") ||
        !p["lon_deg"].is_number()) {
      continue;
    }
    const auto at = frame.LocateGps(p["lat_deg"].get<double>(), p["lon_deg"].get<double>());
    if (!at) continue;
    Json a = PlanJson(*at);
    a["id"] = r.value("id", -1);
    const Json& tracks = r.contains("track_ids") ? r["track_ids"] : Json();
    a["track"] = r.value("in_sight", false) && tracks.is_array() && !tracks.empty() &&
                         tracks.back().is_number_integer()
                     ? tracks.back()
                     : Json(-1);
    a["state"] = r.value("state", "");
    Json flanks = Json::array();
    if (r.contains("flanks") && r["flanks"].is_object()) {
      for (auto it = r["flanks"].begin(); it != r["flanks"].end(); ++it) flanks.push_back(it.key());
    }
    a["flanks"] = flanks;
    a["heading_deg"] =
        r.contains("heading_deg") && r["heading_deg"].is_number() ? r["heading_deg"] : Json();
    a["target"] = r.value("target", false);
    out.push_back(a);
  }
  return out;
}

}  // namespace doac::ui
