// Capture goals per individual: which of its species' flanks (SpeciesProfile
// ::flanks) are still to be photographed, and the short burst of frames
// taken of each one.
//
// A flank is collected with a burst: the first qualifying frame starts it,
// further qualifying frames of the same flank are taken at least
// frame_interval_s apart until frames_per_flank are kept or burst_s has
// passed. The exports then keep the best frames by quality score
// (media/capture_quality.h). Individuals are the tracker's ids.
//
//   FlankGoals g(cfg);
//   SpeciesProfile aim = s.WithGoals(g.Goals(id, s));  // surfaces to aim at now
//   if (g.Ready(id, t) && qualifies(aim)) g.Captured(id, flank, t);
//   g.Update(id, t);                                    // ends bursts on time
//   if (g.Complete(id, s)) ...move on
#ifndef DOAC_MISSION_FLANK_GOALS_H_
#define DOAC_MISSION_FLANK_GOALS_H_

#include <map>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "mission/species.h"

namespace doac {

// Section mission.orbit: flank_frames, flank_frame_interval_s, flank_burst_s.
struct FlankBurstConfig {
  int frames_per_flank = 5;       // candidate frames per flank (the exports keep the best K)
  double frame_interval_s = 0.4;  // between two frames of one burst
  double burst_s = 4.0;           // a burst ends this long after its first frame
};
FlankBurstConfig FlankBurstConfigFromConfig(const Json& config);

class FlankGoals {
 public:
  explicit FlankGoals(FlankBurstConfig cfg = {}) : cfg_(cfg) {}

  // The poses to aim at now for individual `id` of species `s`: the flank
  // of a burst in progress; else the flanks not yet collected; for a
  // species without flanks, every surface until the first burst is done.
  // Empty when the individual is complete.
  std::vector<Pose> Goals(int id, const SpeciesProfile& s) const;
  // Every flank collected (for a species without flanks: one burst done).
  bool Complete(int id, const SpeciesProfile& s) const;
  // True when a frame of `id` may be taken at time t (no frame of its burst
  // within frame_interval_s).
  bool Ready(int id, double t) const;
  // A frame of `flank` was taken at t: starts a burst or adds to it; a full
  // burst collects the flank.
  void Captured(int id, Pose flank, double t);
  // Ends a burst whose time is up; true when that collected a flank now.
  bool Update(int id, double t);
  // Ends any burst of `id` now, collecting its flank (target timeout).
  void Finish(int id);
  bool InBurst(int id) const;
  // Individual `from` turned out to be `into`: `into` gets its collected
  // flanks (and its burst, when `into` has none); `from` is forgotten.
  void Merge(int from, int into);
  // Flanks collected so far, in the order they were.
  std::vector<Pose> Collected(int id) const;

 private:
  struct State {
    std::vector<Pose> collected;
    bool in_burst = false;
    Pose burst_flank = Pose::kFront;
    double burst_start = 0, last_frame = 0;
    int burst_frames = 0;
  };
  void Close(State* s);

  FlankBurstConfig cfg_;
  std::map<int, State> by_id_;
};

}  // namespace doac

#endif  // DOAC_MISSION_FLANK_GOALS_H_
