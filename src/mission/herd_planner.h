// The herd planner: which (individual, flank) to fly to next, from where,
// and how to get there without disturbing anyone.
//
// A flank is seen broadside from a viewpoint on the line through the animal
// at right angles to its heading, capture_range_m away (slant), at the
// height that gives the camera view_depression_deg. Each candidate viewpoint
// is scored by expected gain over cost:
//
//   gain  = the needed flanks it sees: its own, plus every other rostered
//           animal in the camera's view from there whose estimated heading
//           shows a needed flank within flank_tolerance_deg at a usable
//           range; each weighted down by the age of its heading estimate
//   cost  = flight time there (climb to transit_alt_m, fly, descend) plus
//           settle_s, plus risk_weight_s x the disturbance risk
//   risk  = for every rostered animal, sum of (1 - d/FID)^2 over the path's
//           samples and the viewpoint, d = hypot(horizontal distance,
//           altitude_weight x height above the animal) and FID its
//           species' flight_initiation_m x fid_margin
//
// A viewpoint whose disturbance distance to any animal seen within
// position_age_s is below min_fid_share of that FID is not considered at
// all. Each flank has three candidate viewpoints: on the broadside line and
// view_offset_deg round either way (still inside the flank's tolerance). Positions are in the
// roster's local frame (north, east metres).
//
// With pounce on, the drone does not wait at the viewpoint. It waits at the
// plan's watch point: on the same line of sight, farther out and higher, the
// lowest point of it where every animal's disturbance distance is at least
// watch_share of its FID (at most the transit height). The camera sees the
// animal from the viewpoint's bearing there, so its pose says whether the
// flank is showing; only then does the drone go down the line of sight to
// the viewpoint (pounce_speed_mps), take the burst and climb back. Waiting,
// which is most of the time, happens outside every FID.
//
//   HerdPlanner p(HerdConfigFromConfig(cfg));
//   std::optional<HerdPlan> plan = p.Plan(roster, species_of, drone, now);
//   Command c = p.Steer(*plan, roster, species_of, drone, max_speed);
#ifndef DOAC_MISSION_HERD_PLANNER_H_
#define DOAC_MISSION_HERD_PLANNER_H_

#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "mission/herd_roster.h"
#include "mission/species.h"

namespace doac {

// Section mission.herd. SI units.
struct HerdConfig {
  bool enabled = true;              // plan the herd (needs GPS telemetry); false: one by one
  double capture_range_m = 20;      // slant distance from a viewpoint to its animal
  double max_fill = 0.6;            // ...farther for an animal that would fill more of the frame
  double view_depression_deg = 34;  // camera depression at the viewpoint (camera pitch unknown)
  // With the camera's pitch known (telemetry or vehicle.gimbal_pitch_deg):
  // the depression at the viewpoint is that pitch below the horizon plus
  // view_below_axis_deg (the animal a little below the frame's centre),
  // at most max_view_depression_deg. A steeper camera lets the viewpoint
  // stand higher at the same slant range, farther from every animal in the
  // disturbance metric (notes/issue-22.md: camera at -40 deg, 4.83 animals
  // with both flanks per flight against 3.15 at -30).
  bool view_follows_camera = true;
  double view_below_axis_deg = 4;
  double max_view_depression_deg = 41;  // the usable rule allows 45 at the camera
  double transit_alt_m = 20;            // height between viewpoints
  double descend_radius_m = 10;         // start descending this far from the viewpoint
  double arrive_radius_m = 2.5;         // at the viewpoint within this (horizontal)
  double stage_m = 20;  // the last run to a viewpoint, along its line of sight, descending
  double transit_speed_mps = 3.0;     // far from every animal
  double near_speed_mps = 1.0;        // within slow_share x an animal's FID
  double slow_share = 1.1;            // (at the transit height no zebra is that close)
  double vertical_speed_mps = 1.0;    // climb and descent
  double settle_s = 4;                // added to every plan's flight time
  double dwell_s = 15;                // wait at a viewpoint this long for the flank, then replan
  double sight_s = 4;                 // ...but leave after this long without the animal in sight
  double replan_s = 3;                // re-score the plan this often while flying
  double keep_radius_m = 6;           // a kept plan is dropped when its animal moved farther
  double switch_gain = 1.3;           // a new plan must beat the current one by this factor
  double altitude_weight = 1.5;       // height above an animal counts this much in d
  double fid_margin = 1.0;            // FID used = species flight_initiation_m x this
  double min_fid_share = 0.9;         // refuse viewpoints with d below this share of a FID
  double risk_weight_s = 60;          // seconds of cost per unit of risk
  double flank_tolerance_deg = 22.5;  // another animal's flank counts within this
  double heading_age_s = 20;          // heading weight e^(-age / heading_age_s)
  double position_age_s = 120;        // positions older than this are not planned on
  double fov_deg = 24;                // viewing cone for other animals at the viewpoint
  double view_offset_deg = 12;        // viewpoints also this far round either way (a safer spot)
  double max_overlap_frac = 0.15;     // opportunistic capture: overlap with another box at most
  bool round_any = true;  // at the viewpoint circle to the flank from any pose (else one class off)
  bool pounce = true;     // wait at the watch point, go in when the flank shows
  double watch_share = 1.1;       // watch point: every disturbance distance >= this x FID
  double pounce_speed_mps = 3.0;  // down the line of sight to the viewpoint
  double abort_s = 0.7;           // a pounce is called off when the flank is not seen this long
  double pair_bonus = 1.0;        // extra gain of a flank whose mirror flank is in hand
  double max_run_m = 15.0;        // going in on any animal seen showing a needed flank: this far
};
HerdConfig HerdConfigFromConfig(const Json& config);

struct HerdPlan {
  int individual = -1;  // roster id
  Pose flank = Pose::kLeft;
  double north_m = 0, east_m = 0, alt_m = 0;  // viewpoint
  double look_rad = 0;                        // bearing from the viewpoint to the animal
  double animal_n = 0, animal_e = 0;          // where the animal was when planned
  double offset_rad = 0;                      // off the broadside line (view_offset_deg)
  double gain = 0, cost_s = 0, risk = 0;
  int also_sees = 0;  // other needed flanks from there
  // The watch point (pounce): on the line of sight, outside every FID.
  double watch_n = 0, watch_e = 0, watch_alt = 0;
  double score() const { return cost_s > 0 ? gain / cost_s : 0; }
};

// The drone in the roster's frame.
struct DronePose {
  double north_m = 0, east_m = 0, alt_m = 0;
  double yaw_rad = 0;
};

// What the planner needs of the mission: the species of a roster entry and
// the flanks it still needs.
using SpeciesOfEntry = std::function<const SpeciesProfile&(const RosterEntry&)>;
using NeededFlanks = std::function<std::vector<Pose>(const RosterEntry&)>;

class HerdPlanner {
 public:
  explicit HerdPlanner(const HerdConfig& cfg) : cfg_(cfg) {}

  // The best plan now, or nullopt when no available individual with a
  // position, a heading and a needed flank can be reached safely.
  std::optional<HerdPlan> Plan(const HerdRoster& roster, const SpeciesOfEntry& species,
                               const NeededFlanks& needed, const DronePose& drone, double t) const;
  // The same plan re-scored from where the drone is now (its animal may have
  // moved or turned); nullopt when it is no longer possible.
  std::optional<HerdPlan> Rescore(const HerdPlan& plan, const HerdRoster& roster,
                                  const SpeciesOfEntry& species, const NeededFlanks& needed,
                                  const DronePose& drone, double t) const;

  // `plan` as it is (its viewpoint kept), while it is still possible: its
  // individual available and within keep_radius_m of where the plan saw
  // it, and the viewpoint still outside min_fid_share of every FID.
  std::optional<HerdPlan> Keep(const HerdPlan& plan, const HerdRoster& roster,
                               const SpeciesOfEntry& species, double t) const;

  // The body-frame command that flies toward `plan`'s viewpoint: high
  // between viewpoints, slower near animals, pushed up and away from any
  // animal whose disturbance distance is inside its FID, yawing toward the
  // animal. Horizontal speed at most max_speed_mps.
  // With pounce on it flies to the watch point, and with `go_in` down the
  // line of sight from there to the viewpoint at pounce_speed_mps.
  Command Steer(const HerdPlan& plan, const HerdRoster& roster, const SpeciesOfEntry& species,
                const DronePose& drone, double max_speed_mps, bool go_in = false) const;
  // True when the drone is at the viewpoint (horizontal and height).
  bool Arrived(const HerdPlan& plan, const DronePose& drone) const;
  // True when the drone is at the watch point.
  bool AtWatch(const HerdPlan& plan, const DronePose& drone) const;
  // Sets plan.watch_*: the lowest point of the line of sight behind the
  // viewpoint where ClosestShare >= watch_share (steps of 0.5 m), at most
  // max(transit_alt_m, viewpoint height).
  void SetWatch(HerdPlan* plan, const HerdRoster& roster, const SpeciesOfEntry& species,
                double t) const;
  // True on the last stage_m run along the viewpoint's line of sight (or
  // at the viewpoint): the plan is kept while it stays possible.
  bool OnFinalRun(const HerdPlan& plan, const DronePose& drone) const;

  // Disturbance distance from a drone at (n, e, alt) to `r` (see above).
  double DisturbanceDistance(const RosterEntry& r, const SpeciesProfile& s, double n, double e,
                             double alt) const;
  // Sum over rostered animals of (1 - d/FID)^2 where d < FID, at one point.
  double RiskAt(const HerdRoster& roster, const SpeciesOfEntry& species, double n, double e,
                double alt) const;
  // The smallest d / FID over rostered animals at one point (large when none).
  // With t >= 0 only animals whose position is younger than position_age_s count.
  double ClosestShare(const HerdRoster& roster, const SpeciesOfEntry& species, double n, double e,
                      double alt, double t = -1) const;
  // The viewpoint of `flank` of `r` (north, east, alt and look bearing),
  // turned by `offset_rad` around the animal off the broadside line.
  HerdPlan Viewpoint(const RosterEntry& r, Pose flank, double offset_rad = 0) const;
  // A pounce on what the camera shows now: the viewpoint of `flank` of `r`
  // on the line of sight from the drone (bearing `look_rad`), its watch
  // point where the drone is. nullopt when that viewpoint is closer than
  // min_fid_share to any animal or more than max_run_m from the drone.
  std::optional<HerdPlan> SeenNow(const RosterEntry& r, Pose flank, double look_rad,
                                  const HerdRoster& roster, const SpeciesOfEntry& species,
                                  const DronePose& drone, double t) const;

  // The camera's focal length and frame height (px): a tall animal's
  // viewpoint is moved out until it fills at most max_fill of the frame.
  void SetCamera(double focal_px, int frame_h) {
    focal_px_ = focal_px;
    frame_h_ = frame_h;
  }
  // The camera's pitch (deg, 0 horizon, -90 nadir; NaN: unknown), for
  // view_follows_camera.
  void SetCameraPitch(double pitch_deg) { camera_pitch_deg_ = pitch_deg; }
  // The camera depression at viewpoints now (deg).
  double DepressionDeg() const;
  const HerdConfig& config() const { return cfg_; }

 private:
  // Metres the drone is short of the viewpoint along its line of sight.
  double Behind(const HerdPlan& plan, const DronePose& drone) const;
  // True when the straight line from (n0, e0) to (n1, e1) at `alt` keeps
  // ClosestShare >= watch_share (sampled every 2 m).
  bool ClearPath(const HerdRoster& roster, const SpeciesOfEntry& species, double n0, double e0,
                 double n1, double e1, double alt) const;
  Command SteerPounce(const HerdPlan& plan, const HerdRoster& roster, const SpeciesOfEntry& species,
                      const DronePose& drone, double max_speed_mps, bool go_in) const;
  // Within arrive_radius_m (and 1.5 m of height) of a point.
  bool Within(double n, double e, double alt, const DronePose& drone) const;
  // Low and about to enter a FID: flying (vn, ve) for 2 s while climbing
  // brings the drone closer to some animal's FID than it is now.
  bool EntersFid(const HerdRoster& roster, const SpeciesOfEntry& species, const DronePose& drone,
                 double vn, double ve) const;
  // North/east velocity (capped at max_speed_mps) and climb rate as a
  // body-frame command, yawing toward the plan's animal.
  Command ToBody(const HerdPlan& plan, const HerdRoster& roster, const DronePose& drone, double vn,
                 double ve, double up, double max_speed_mps) const;
  // Horizontal velocity plus climb that keeps clear of every animal but
  // `except`: pushed away from and up out of any FID's min_fid_share.
  void PushOut(const HerdRoster& roster, const SpeciesOfEntry& species, const DronePose& drone,
               int except, double* vn, double* ve, double* want_alt) const;
  std::optional<HerdPlan> Score(HerdPlan p, const HerdRoster& roster, const SpeciesOfEntry& species,
                                const NeededFlanks& needed, const DronePose& drone, double t) const;
  HerdConfig cfg_;
  double focal_px_ = 0;
  int frame_h_ = 0;
  double camera_pitch_deg_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace doac

#endif  // DOAC_MISSION_HERD_PLANNER_H_
