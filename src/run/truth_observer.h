// The simulator's ground truth, watching a mission as a MissionObserver:
//
//  - safety: the closest 3-D approach to any animal, standoff violations
//    (flying toward an animal already inside safety.min_standoff_m) and
//    geofence exits, every tick, before the world moves on;
//  - captures: each one judged on the exposure its box came from
//    (sim/usable.h), never on perception;
//  - files (with out_dir): captures_truth.csv, one row per capture, and
//    trajectory.png, the top-down map of the mission.
//
// The in-process simulator and SITL both use it, so their metrics and files
// mean the same.
#ifndef DOAC_RUN_TRUTH_OBSERVER_H_
#define DOAC_RUN_TRUTH_OBSERVER_H_

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "mission/controller.h"
#include "run/mission_loop.h"
#include "run/sim_source.h"
#include "sim/render.h"
#include "sim/usable.h"

namespace doac {

// One capture and the truth about it.
struct SimCapture {
  double t = 0;
  int64_t frame_idx = 0;
  std::string reason;  // the controller's
  int animal_id = -1;  // -1: no animal under the box (false positive)
  bool usable = false;
  std::string why;  // first failing rule ("pose", "small", ...), "" when usable
  Box box;          // the controller's box
  Box true_box;
  Pose reported_pose = Pose::kFront;
  Pose true_pose = Pose::kFront;
  double rel_azimuth_deg = 0, depression_deg = 0, slant_m = 0;
  double drone_n = 0, drone_e = 0, animal_n = 0, animal_e = 0;
  // Distance (m) from the record's animal position to the truth; -1 when
  // the record has none or no animal was under the box.
  double position_error_m = -1;
  // The written full frame (captures/*.jpg; "" when nothing was written).
  std::string image;
};

// Judges a capture against the ground truth of the exposure its box came
// from: the view overlapping the box best (IoU >= 0.3) is the animal that was
// photographed. Fills everything but the drone and animal positions.
SimCapture JudgeCapture(const CaptureDecision& decision, double t, int64_t frame_idx,
                        const std::vector<sim::AnimalView>& views,
                        const sim::UsableCriteria& usable);

struct TruthConfig {
  sim::UsableCriteria usable;
  double min_standoff_m = 10;      // safety.min_standoff_m
  double geofence_radius_m = 300;  // safety.geofence_radius_m
  std::string out_dir;             // empty: no files
};

// What ground truth says about a whole mission.
struct TruthTally {
  int captures = 0;
  int usable_captures = 0;
  int distinct_usable = 0;             // individuals with at least one usable capture
  double time_to_first_usable_s = -1;  // -1: none
  double min_distance_m = 1e9;         // closest 3-D approach to any animal
  int standoff_violations = 0;
  int geofence_violations = 0;
  // Individuals with a usable capture of their left / right flank / both
  // (the flank the camera truly saw).
  int usable_left = 0, usable_right = 0, both_flanks_usable = 0;
  std::vector<double> position_errors_m;  // per capture with a position
  // Herd coverage: the herd's size, and when half of it and all of it had
  // both flanks usable (-1: never); disturbance back-offs the controller
  // started (ControlOutput::backoff).
  int herd_size = 0;
  double time_to_half_herd_s = -1, time_to_whole_herd_s = -1;
  int backoffs = 0;
};

class GroundTruthObserver : public MissionObserver {
 public:
  // `source` (and its world) must outlive the observer.
  GroundTruthObserver(const SimCameraSource* source, const TruthConfig& cfg);

  void OnFrame(const FrameEvent& e) override;
  void OnCapture(const MissionCapture& c) override;
  void OnEnd(const MissionResult& r) override;

  const TruthTally& tally() const { return tally_; }
  const std::vector<SimCapture>& captures() const { return captures_; }

 private:
  const SimCameraSource* source_;
  TruthConfig cfg_;
  TruthTally tally_;
  std::vector<SimCapture> captures_;
  std::set<int> usable_ids_;
  std::set<int> usable_left_ids_, usable_right_ids_;
  bool in_standoff_ = false, outside_fence_ = false;
  std::unique_ptr<LineWriter> truth_csv_;
  sim::TrajectoryPicture pic_;
};

}  // namespace doac

#endif  // DOAC_RUN_TRUTH_OBSERVER_H_
