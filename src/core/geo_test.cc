#include "core/geo.h"

#include <gtest/gtest.h>

namespace doac {
namespace {

TEST(Geo, LocalAndGeoAreInverses) {
  double lat, lon, n, e;
  LocalToGeo(0.29, 36.9, 1000, -250, &lat, &lon);
  EXPECT_NEAR((lat - 0.29) * 111319.5, 1000, 1);  // ~111.3 km per degree of latitude
  EXPECT_LT(lon, 36.9);
  GeoToLocal(0.29, 36.9, lat, lon, &n, &e);
  EXPECT_NEAR(n, 1000, 1e-6);
  EXPECT_NEAR(e, -250, 1e-6);
  // East metres per degree shrink with latitude.
  LocalToGeo(60, 10, 0, 1000, &lat, &lon);
  EXPECT_NEAR((lon - 10) * 111319.5 * 0.5, 1000, 1);
}

}  // namespace
}  // namespace doac
