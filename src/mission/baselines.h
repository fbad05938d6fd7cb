// The simulator's two baselines, built on the same tracking, pose fusion
// and capture rule as the orbit profile, so a comparison measures the
// flight policy alone.
//   "hover": never moves; captures whenever an animal qualifies.
//   "track": herd tracking as field drones do it (FACTS.md, maneuver
//            testbed TRACK): yaw to keep the herd centroid inside the centre
//            band of the frame, fly forward or back to keep the mean longest
//            box side within +-tolerance of a target size; captures whenever
//            an animal qualifies. Gains in mission.track.
#ifndef DOAC_MISSION_BASELINES_H_
#define DOAC_MISSION_BASELINES_H_

#include "mission/controller.h"
#include "mission/orbit_config.h"
#include "mission/tracked_scene.h"

namespace doac {

class HoverController : public Controller {
 public:
  explicit HoverController(const Json& config) : scene_(config) {}
  ControlOutput Step(const FrameInput& frame) override;
  bool Done() const override { return false; }
  std::string Name() const override { return "hover"; }

 private:
  TrackedScene scene_;
};

struct TrackBaselineConfig {
  double target_side_px = 500;  // mean longest box side to hold
  double tolerance = 0.25;      // +-25 % band with no forward motion
  double centre_band = 0.5;     // centroid kept inside the centre 50 % of the width
  double speed_mps = 1.0;       // forward / backward speed outside the band
  double yaw_gain = 1.0;        // rad/s per rad of centroid bearing outside the band
};
TrackBaselineConfig TrackBaselineFromConfig(const Json& config);  // mission.track

class TrackController : public Controller {
 public:
  explicit TrackController(const Json& config);
  ControlOutput Step(const FrameInput& frame) override;
  // A copy of this controller decides on the scene predicted to `t`.
  std::optional<ControlOutput> Predict(double t,
                                       const std::optional<Telemetry>& telemetry) const override;
  bool Done() const override { return false; }
  std::string Name() const override { return "track"; }

 private:
  // Everything Step does after the scene took the frame.
  ControlOutput Decide();

  TrackBaselineConfig cfg_;
  OrbitConfig limits_;  // standoff and speed limits, shared with orbit
  TrackedScene scene_;
  Command last_cmd_;
  bool stepped_ = false;
};

}  // namespace doac

#endif  // DOAC_MISSION_BASELINES_H_
