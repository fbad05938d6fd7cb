// Multi-object tracking, ByteTrack style: Kalman-predicted boxes are matched
// first to confident detections, then the tracks left over to the weak ones
// (an animal half hidden in grass still keeps its id). Tracks that miss a
// frame are kept "lost", coasting on their velocity, for max_age frames, so
// ids survive short occlusions and animals crossing each other.
#ifndef DOAC_TRACKING_BYTE_TRACKER_H_
#define DOAC_TRACKING_BYTE_TRACKER_H_

#include <functional>
#include <utility>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "tracking/kalman_box.h"

namespace doac {

struct TrackerConfig {
  float high_conf = 0.5f;        // first-stage detections
  float low_conf = 0.1f;         // second stage: low_conf <= conf < high_conf
  float new_track_conf = 0.6f;   // unmatched detections above this start a track
  float match_iou = 0.2f;        // first stage: min IoU to a predicted box
  float low_match_iou = 0.5f;    // second stage (weak detections must overlap well)
  float tentative_iou = 0.3f;    // matching not yet confirmed tracks
  int min_hits = 2;              // detections before a track is confirmed
  int max_age = 30;              // frames a lost track is kept
  double default_dt = 1.0 / 30;  // used when frame times do not advance
};
// Reads section "mission.tracker"; throws doac::Error for bad values.
TrackerConfig TrackerConfigFromConfig(const Json& config);

enum class TrackState { kTentative, kTracked, kLost };

struct Track {
  int id = 0;
  TrackState state = TrackState::kTentative;
  KalmanBox filter;
  Detection det;   // the newest matched detection (raw box, pose, class)
  int hits = 0;    // matched detections so far
  int misses = 0;  // frames since the last match
  double first_t = 0, last_t = 0;
  bool confirmed() const { return state != TrackState::kTentative; }
  bool updated() const { return misses == 0; }
  // Kalman estimate: the predicted box while lost.
  Box box() const { return filter.box(); }
  double vx() const { return filter.vx(); }  // px/s
  double vy() const { return filter.vy(); }
};

struct Track;
// Where the camera's own motion moves a track's image over `dt` seconds
// (dx, dy in px). With it the Kalman velocities are the animals' own motion.
using CameraMotion = std::function<std::pair<double, double>(const Track&, double dt)>;

class ByteTracker {
 public:
  explicit ByteTracker(const TrackerConfig& cfg = TrackerConfig()) : cfg_(cfg) {}

  // Associates one frame's detections taken at time `t` (seconds). Returns
  // the detections with track_id set (-1 when a detection belongs to no
  // confirmed track). `camera`, when given, shifts every predicted box by
  // the image motion the drone caused since the last frame.
  std::vector<Detection> Update(const std::vector<Detection>& dets, double t,
                                const CameraMotion& camera = nullptr);

  // This tracker moved ahead to time `t` without a new frame, for control
  // between detections: every Kalman state predicted from its last update
  // (shifted by `camera` for the image motion over that time) and every
  // track's newest detection box moved with it (its centre by the same
  // displacement, its size by the same ratio), so a box seen on the last
  // frame is where the track's velocity puts it now. Ids, states, hits and
  // misses stay as they are; `*this` is not touched. A `t` not after the
  // last Update's returns the tracker unchanged.
  ByteTracker Predicted(double t, const CameraMotion& camera = nullptr) const;

  // Live tracks (tentative, tracked and lost), in creation order.
  const std::vector<Track>& tracks() const { return tracks_; }
  // The track with `id`, or nullptr when it is gone.
  const Track* Find(int id) const;
  void Reset();

 private:
  TrackerConfig cfg_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  bool has_t_ = false;
  double last_t_ = 0;
};

}  // namespace doac

#endif  // DOAC_TRACKING_BYTE_TRACKER_H_
