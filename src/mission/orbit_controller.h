// Profile "orbit" (the default for flight): detect, orient, approach and
// capture with physics that work in the field, for every animal in turn.
//
// - Tracks all animals (ByteTrack) and fuses each one's pose over time.
// - Picks the largest not-yet-done animal. While its surface of interest is
//   not confirmed, circles it (sideways velocity plus the yaw rate that keeps
//   it centred) at mission.orbit.orbit_radius_m, the way orbit_direction.h
//   says; once confirmed, flies toward it, centring by yaw and slowing as the
//   box nears the capture size, never closer than standoff_m.
// - Captures when the surface is seen, the box meets mission.capture and is
//   clear of the frame edges (climbing or descending to bring it back, and
//   backing off when it fills the frame). Each individual has capture goals
//   (flank_goals.h): after a burst of frames of its first flank the drone
//   circles on around the same animal to the missing flank; when every
//   flank is collected, or after target_timeout_s per flank, it marks the
//   animal done and moves on.
// - The disturbance guard suspends all of this while animals flee.
//
// With GPS telemetry and mission.herd.enabled (the default) it surveys the
// herd instead of one animal at a time:
// - every animal seen joins the herd roster (herd_roster.h), which keeps
//   its flanks across track losses; capture goals are per individual;
// - every animal in the frame that meets the capture criteria with a flank
//   it still needs is captured (opportunistic capture), not only the target;
// - the herd planner (herd_planner.h) picks the next (individual, flank)
//   by gain over cost and flies to its viewpoint high, slowly near animals
//   and outside their flight-initiation distances; after dwell_s there
//   without the flank it plans again;
// - when the guard trips it backs off: climbs to the transit height and
//   retreats, puts the animals involved on cool-down and plans elsewhere.
// Commands are SI, body frame (core/types.h Command).
#ifndef DOAC_MISSION_ORBIT_CONTROLLER_H_
#define DOAC_MISSION_ORBIT_CONTROLLER_H_

#include "mission/controller.h"
#include "mission/disturbance_guard.h"
#include "mission/flank_goals.h"
#include "mission/herd_planner.h"
#include "mission/herd_roster.h"
#include "mission/orbit_config.h"
#include "mission/tracked_scene.h"

namespace doac {

class OrbitController : public Controller {
 public:
  explicit OrbitController(const Json& config);
  ControlOutput Step(const FrameInput& frame) override;
  // A copy of this controller decides on the scene predicted to `t`.
  std::optional<ControlOutput> Predict(double t,
                                       const std::optional<Telemetry>& telemetry) const override;
  bool Done() const override { return done_; }
  std::string Name() const override { return "orbit"; }
  Json RosterJson() const override { return roster_.ToJson(); }
  int64_t RosterVersion() const override { return roster_.version(); }
  // The appearance check's verdict: the roster merges the two entries.
  void OnAppearance(const AppearanceVerdict& v) override;

  int target_id() const { return target_; }
  int orbit_direction() const { return dir_; }
  int captures() const { return captures_; }
  const FlankGoals& goals() const { return goals_; }
  const HerdRoster& roster() const { return roster_; }
  const std::optional<HerdPlan>& plan() const { return plan_; }
  int backoffs() const { return backoffs_; }

 private:
  // Everything Step does after the scene took the frame, at time `t`.
  ControlOutput Decide(double t);
  // The one-at-a-time profile (no GPS, or mission.herd.enabled false).
  void OneAtATime(double t, ControlOutput* out);
  void Search(ControlOutput* out) const;
  // Chooses the next target; false when there is none.
  bool PickTarget(double t);
  void Release(bool done);
  // Forward speed that closes in on `range` without passing the standoff.
  float StandoffLimited(float forward, double range) const;
  void Orient(const Track& t, double range, double bearing, ControlOutput* out);
  void Approach(const Track& t, double range, double bearing, ControlOutput* out);
  // The target is seen this frame: capture, approach or orient.
  void Pursue(const Track& t, double time, ControlOutput* out);
  void CaptureFlank(const Track& t, const std::string& reason, double time, ControlOutput* out);
  // A flank of the target was collected: the next one, or the next animal.
  void FlankDone(const Track& t, double time);
  // The target's species with its surfaces narrowed to its current goals.
  SpeciesProfile Aim(const Track& t) const;
  // True when `b` is clear of every frame edge by edge_margin_frac.
  // (`margin_scale` times it: opportunistic captures keep twice the margin,
  // since nobody frames an animal that is not the target.)
  bool Framed(const Box& b, double margin_scale = 1.0) const;
  // Near the top or bottom edge: climb or descend to centre the box.
  void FrameVertically(const Box& b, double range, ControlOutput* out) const;
  bool FillsFrame(const Box& b) const;
  // Circling distance for `t`: orbit_radius_m, or farther for a tall animal.
  double OrbitRadius(const Track& t) const;

  // The guard on this frame, `target` (may be null) and the judged group.
  GuardVerdict CheckGuard(double t, const Track* target);
  // A track's speed for the guard (BL/s): in the image, and with the herd
  // rostered no more than on the ground.
  double GuardSpeed(const Track& t) const;
  // The roster's individual behind track `t` (capture goals are kept per
  // individual).
  int Rid(const Track& t) const;
  // Herd survey (see above): the drone in the roster's frame, when known.
  bool HerdPose(DronePose* dp) const;
  void HerdDecide(double t, const DronePose& dp, ControlOutput* out);
  // Every qualifying animal of this frame not captured yet: captured.
  void Opportunistic(double t, ControlOutput* out);
  // The flanks `r` still needs (skipping ones given up on recently).
  std::vector<Pose> Needed(const RosterEntry& r, double t) const;
  const SpeciesProfile& SpeciesOfEntry(const RosterEntry& r) const;
  // Share of `b` covered by other boxes of this frame.
  double Overlap(const Track& t) const;
  void CollectedFlank(int rid, const Track& t);
  // True when `tr`'s fused pose shows `flank` (enough views, above the gate).
  bool ShowsFlank(const Track* tr, Pose flank) const;
  // The plan's viewpoint into `out`, and its name ("#3 left").
  void ShowViewpoint(ControlOutput* out) const;
  std::string PlanName() const;
  // At the viewpoint: centred on `tr`, framed, never lower than the viewpoint.
  void HoldAtViewpoint(const DronePose& dp, const Track& tr, ControlOutput* out) const;
  // The pounce part of HerdDecide once a plan is chosen.
  void PounceDecide(double t, const DronePose& dp, const Track* tr, ControlOutput* out);

  OrbitConfig cfg_;
  HerdConfig herd_cfg_;
  HerdRoster roster_;
  AppearanceAsker appearance_;
  HerdPlanner planner_;
  std::optional<HerdPlan> plan_;
  double plan_t_ = -1e9, arrive_t_ = -1, target_seen_t_ = -1;
  // Pounce (mission.herd.pounce): at the watch point since, going in, the
  // plan's flank last seen.
  double watch_t_ = -1, flank_seen_t_ = -1, pounce_t_ = -1;
  bool pouncing_ = false;
  std::map<std::pair<int, int>, double> given_up_;  // (individual, flank) -> when
  bool guard_was_active_ = false;
  double backoff_until_ = -1;
  int backoffs_ = 0;
  GuardConfig guard_cfg_;
  TrackedScene scene_;
  FlankGoals goals_;
  DisturbanceGuard guard_;
  Command last_cmd_;
  int target_ = -1;
  double target_start_t_ = 0;
  double last_t_ = 0;
  bool has_last_t_ = false;
  bool approaching_ = false;
  int dir_ = 1;
  int captures_ = 0;
  bool done_ = false;
};

}  // namespace doac

#endif  // DOAC_MISSION_ORBIT_CONTROLLER_H_
