#include "core/geo.h"

#include <cmath>

namespace doac {
namespace {
constexpr double kEarthRadiusM = 6378137.0;
constexpr double kDeg = M_PI / 180.0;
}  // namespace

void LocalToGeo(double lat0_deg, double lon0_deg, double north_m, double east_m, double* lat_deg,
                double* lon_deg) {
  *lat_deg = lat0_deg + north_m / kEarthRadiusM / kDeg;
  *lon_deg = lon0_deg + east_m / (kEarthRadiusM * std::cos(lat0_deg * kDeg)) / kDeg;
}

void GeoToLocal(double lat0_deg, double lon0_deg, double lat_deg, double lon_deg, double* north_m,
                double* east_m) {
  *north_m = (lat_deg - lat0_deg) * kDeg * kEarthRadiusM;
  *east_m = (lon_deg - lon0_deg) * kDeg * kEarthRadiusM * std::cos(lat0_deg * kDeg);
}

}  // namespace doac
