// Where the animal stood: the ray from the camera through the bottom centre
// of its box (its feet) meets flat ground at the animal's position.
//
// The camera is the drone's: intrinsics from the "camera" section, looking
// along the drone's heading and pitched down by the gimbal; its height above
// the ground is the telemetry's alt_rel_m. The answer is the animal's
// latitude and longitude and a radius (metres) that holds the truth with
// about one standard deviation of the inputs' errors:
//
//   radius^2 = gps^2 + sum over (altitude, pitch, heading, pixel) of
//              |ground point(input + its sigma) - ground point|^2
//
// each input moved by its own sigma (mission.position). Flat ground is
// assumed; a slope shows up as error, not in the radius.
#ifndef DOAC_MISSION_GROUND_POSITION_H_
#define DOAC_MISSION_GROUND_POSITION_H_

#include <optional>

#include "core/config.h"
#include "core/types.h"

namespace doac {

// One-sigma errors of what goes into the geometry (section mission.position).
struct PositionErrors {
  double gps_sigma_m = 2.0;             // the drone's own horizontal position
  double altitude_sigma_m = 1.0;        // height above the animal's ground
  double pitch_sigma_deg = 1.0;         // gimbal pitch
  double heading_sigma_deg = 3.0;       // compass heading
  double box_bottom_sigma_frac = 0.03;  // box bottom, as a share of the box height
  double min_depression_deg = 3;        // a ray flatter than this gives no position
};
PositionErrors PositionErrorsFromConfig(const Json& config);  // mission.position

struct GroundFix {
  double north_m = 0, east_m = 0;  // animal minus drone, metres on the ground
  double lat_deg = 0, lon_deg = 0;
  double range_m = 0;        // horizontal drone-to-animal distance
  double uncertainty_m = 0;  // one-sigma radius (see above)
};

// The ground offset (north, east; metres from the point under the camera)
// of the ray through pixel (u, v) of a frame `frame_w` x `frame_h` taken by
// `camera`, for a camera `height_m` above the ground, heading `yaw_rad`
// (0 = north, clockwise) and pitch `pitch_deg` (0 = horizon, -90 = nadir).
// False when the ray does not go down by at least `min_depression_deg`.
bool RayToGround(double u, double v, int frame_w, int frame_h, const CameraConfig& camera,
                 double height_m, double yaw_rad, double pitch_deg, double min_depression_deg,
                 double* north_m, double* east_m);

// The animal under `box` (full-frame pixels) seen with telemetry `tel`.
// nullopt without GPS, without a height above ground, or when the box's
// bottom is at or above the horizon.
std::optional<GroundFix> LocateOnGround(const Box& box, int frame_w, int frame_h,
                                        const CameraConfig& camera, const Telemetry& tel,
                                        const PositionErrors& errors);

// Latitude and longitude `north_m` / `east_m` from (lat, lon): a local
// equirectangular step, exact to millimetres within a few kilometres.
void OffsetLatLon(double lat_deg, double lon_deg, double north_m, double east_m, double* lat_out,
                  double* lon_out);
// Horizontal distance (m) between two nearby points, the inverse of OffsetLatLon.
double LatLonDistanceM(double lat1_deg, double lon1_deg, double lat2_deg, double lon2_deg);

}  // namespace doac

#endif  // DOAC_MISSION_GROUND_POSITION_H_
