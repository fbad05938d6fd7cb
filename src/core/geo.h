// Latitude / longitude <-> local north / east metres around an origin
// (equirectangular projection on the WGS-84 equatorial radius: fine within
// ~10 km, which covers a drone's flight). The simulator places its world
// with it and real vehicles that report only GPS (the Anafi) derive their
// local NED position with it.
#ifndef DOAC_CORE_GEO_H_
#define DOAC_CORE_GEO_H_

namespace doac {

void LocalToGeo(double lat0_deg, double lon0_deg, double north_m, double east_m, double* lat_deg,
                double* lon_deg);
void GeoToLocal(double lat0_deg, double lon0_deg, double lat_deg, double lon_deg, double* north_m,
                double* east_m);

}  // namespace doac

#endif  // DOAC_CORE_GEO_H_
