// The on-board appearance check, mission side: is a newly rostered animal
// one the flight has already photographed? The herd roster ties a new track
// to an earlier individual by ground position and size only
// (mission/herd_roster.h); an animal that walked off while out of sight, or
// one seen again after max_assoc_gap_s, gets a new entry, and the survey
// would photograph it again. Its coat says who it is.
//
// The controller never waits for the answer. Each frame AppearanceAsker picks
// the crops worth asking about (a new entry's track showing a flank, big
// enough, that some other individual of its class has a capture of) and puts
// them in ControlOutput::appearance; the mission loop hands their pixels to a
// matcher on another thread (identify/appearance_service.h) together with
// the crops of every capture made; verdicts come back ticks later through
// Controller::OnAppearance, and the roster merges the new entry into the
// earlier one (HerdRoster::Merge). A left flank is only ever compared with
// left flanks, a right one with right ones.
//
//   AppearanceAsker asker(AppearanceConfigFromConfig(cfg));
//   asker.Ask(roster, scene, t, &out.appearance);  // in the controller's Step
//   ...
//   controller->OnAppearance(verdict);            // when the matcher answers
#ifndef DOAC_MISSION_APPEARANCE_H_
#define DOAC_MISSION_APPEARANCE_H_

#include <map>
#include <utility>
#include <vector>

#include "core/config.h"
#include "core/types.h"

namespace doac {

class HerdRoster;
class TrackedScene;

// Section mission.appearance.
struct AppearanceConfig {
  // Off by default: in the simulated herd it merged ~3 duplicate entries a
  // flight for no measurable gain in flanks (notes/issue-23.md), and the
  // simulator renders and matches every question (12x the wall time).
  bool enabled = false;
  double min_box_px = 150;     // a crop's smaller side must be at least this (pixels)
  double interval_s = 2.0;     // between two questions about one individual's flank
  int max_queries = 4;         // questions per individual and flank, at most
  int max_references = 3;      // capture crops kept per individual and flank
  int max_pending = 8;         // questions waiting for the matcher; more are dropped
  int min_inliers = 40;        // a verdict needs this many verified inliers...
  double min_score = 0.5;      // ...and at least this calibrated score
  bool from_captures = false;  // a capture of a flank is a question too (AskCaptured)
  bool from_tracks = true;     // so are tracked views showing a flank (Ask)
};
AppearanceConfig AppearanceConfigFromConfig(const Json& config);

// One question: does roster individual `individual`, seen as track
// `track_id` in frame `frame_idx` inside `box` showing `flank`, look like one
// of `candidates` (other individuals of its class, out of sight now, with a
// capture of that flank)?
struct AppearanceQuery {
  int individual = -1;
  int track_id = -1;
  Pose flank = Pose::kLeft;
  int64_t frame_idx = 0;
  double t = 0;  // the frame's time
  Box box;
  std::vector<int> candidates;
};

// The matcher's answer to one question: `individual` is `same_as` (score,
// inliers of the spatial check). Only matches that passed min_inliers and
// min_score are reported.
struct AppearanceVerdict {
  int individual = -1;
  int same_as = -1;
  Pose flank = Pose::kLeft;
  double score = 0;
  int inliers = 0;
};

// Which crops of the current frame to ask about. Copyable (the controller's
// predictions copy it); asks nothing when disabled.
class AppearanceAsker {
 public:
  explicit AppearanceAsker(const AppearanceConfig& cfg) : cfg_(cfg) {}
  // Appends this frame's questions to `out`: for each roster entry in sight
  // whose track is confirmed, updated this frame, shows a flank (its fused
  // pose, past the pose gate's min_obs, at least 0.5 probable), with a box
  // of at least min_box_px, and for which some other entry of its class,
  // out of sight, has a capture of that flank; at most one per individual
  // and flank every interval_s, max_queries in all.
  void Ask(const HerdRoster& roster, const TrackedScene& scene, double t,
           std::vector<AppearanceQuery>* out);
  // A capture of `individual`'s `flank` (box `box` of frame `frame_idx`)
  // was decided this frame: with from_captures, the same question about
  // that crop (the best view the flight gets), within the same limits.
  void AskCaptured(const HerdRoster& roster, int individual, Pose flank, const Box& box,
                   int64_t frame_idx, double t, std::vector<AppearanceQuery>* out);
  const AppearanceConfig& config() const { return cfg_; }

 private:
  // The question about `id`'s `side` in `box`, when some candidate has a
  // capture of that side and the limits allow; false otherwise.
  bool Question(const HerdRoster& roster, int id, Pose side, int track_id, const Box& box,
                int64_t frame_idx, double t, std::vector<AppearanceQuery>* out);
  struct Asked {
    int count = 0;
    double last_t = -1e18;
  };
  AppearanceConfig cfg_;
  std::map<std::pair<int, int>, Asked> asked_;  // (individual, flank) -> questions so far
};

}  // namespace doac

#endif  // DOAC_MISSION_APPEARANCE_H_
