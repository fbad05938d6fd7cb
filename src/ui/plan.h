// Plan-view geometry shared by the live page and the review page: every
// position in metres north and east of the mission's origin, so the pages
// draw them with a scale bar and a north arrow and need no map tiles.
#ifndef DOAC_UI_PLAN_H_
#define DOAC_UI_PLAN_H_

#include <optional>

#include "core/config.h"
#include "core/types.h"

namespace doac::ui {

struct PlanPoint {
  double n = 0, e = 0;  // metres north, east of the origin
};

// Places telemetry on the plan: its local NED position when the source has
// one, else its GPS fix relative to an origin (equirectangular; good to
// centimetres over a mission's few hundred metres). The origin is the first
// fix seen, or, once telemetry carries both, the GPS point of local (0, 0),
// so GPS-only positions (an animal's) land in the same local frame.
class PlanFrame {
 public:
  std::optional<PlanPoint> Locate(const Telemetry& t);
  // A GPS position on the plan (nullopt before any origin is known).
  std::optional<PlanPoint> LocateGps(double lat_deg, double lon_deg) const;

 private:
  bool has_origin_ = false, local_origin_ = false;
  double lat0_ = 0, lon0_ = 0;
};

// The ground position of a target `range_m` away at `bearing_rad` from the
// camera axis (clockwise) of a drone at `drone` heading `yaw_rad`; nullopt
// when the range is unknown (< 0).
std::optional<PlanPoint> TargetOnPlan(const PlanPoint& drone, double yaw_rad, double range_m,
                                      double bearing_rad);

inline Json PlanJson(const PlanPoint& p) { return Json{{"n", p.n}, {"e", p.e}}; }

// Every individual of a herd roster (roster.json, mission/herd_roster.h)
// with a position, on the plan: [{n, e, id, track, state, flanks: [names],
// heading_deg | null, target}]; track is the current track id or -1.
// Individuals without a position, or before the plan has an origin, are
// left out.
Json RosterOnPlan(const Json& roster, const PlanFrame& frame);

}  // namespace doac::ui

#endif  // DOAC_UI_PLAN_H_
