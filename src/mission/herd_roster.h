// The herd roster: the one place that knows the herd. Every individual the
// mission has seen gets one entry that outlives its tracks:
//
//  - the tracker ids it has had (a lost and re-found animal keeps its entry:
//    a new track is tied to the entry that is not in sight, of the same
//    class, whose last ground position, moved by what the animal could
//    have walked since, is nearest, and whose size agrees);
//  - its estimated ground position (mission/ground_position.h, from the box
//    bottom, the camera and the telemetry) and heading (from its fused pose
//    and the line of sight);
//  - which flanks are done, with their frames and best quality;
//  - its state: available, cooling down after a disturbance, or done.
//
// Without telemetry (a video replay with no SRT) entries have no position
// and a new track is a new individual, as the tracker ids were before.
//
//   HerdRoster roster(RosterConfigFromConfig(cfg), camera, errors);
//   roster.Update(scene, t);             // after TrackedScene::Update
//   int id = roster.IdOf(track.id);      // the individual behind a track
//   roster.Captured(id, Pose::kLeft, quality, t);
//   Json j = roster.ToJson();            // what roster.json holds
#ifndef DOAC_MISSION_HERD_ROSTER_H_
#define DOAC_MISSION_HERD_ROSTER_H_

#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "mission/ground_position.h"

namespace doac {

class TrackedScene;

// Section mission.roster.
struct RosterConfig {
  double assoc_radius_m = 4.0;      // a re-found track this close to an entry's last position...
  double assoc_speed_mps = 1.0;     // ...plus this much per second out of sight
  double max_assoc_gap_s = 60;      // an entry out of sight longer is not re-associated by position
  double size_tolerance = 0.5;      // apparent heights may differ by this share
  double cooldown_s = 30;           // an individual involved in a disturbance rests this long
  double position_smoothing = 0.3;  // weight of a new ground fix in the running estimate
  double heading_smoothing_s = 1.5;  // time constant of the heading's circular running mean
};
RosterConfig RosterConfigFromConfig(const Json& config);

enum class RosterState { kAvailable, kCoolingDown, kDone };
const char* RosterStateName(RosterState s);  // "available", "cooling_down", "done"

struct FlankRecord {
  int frames = 0;
  double best_quality = 0;
  double first_t = -1;  // when its first frame was taken
};

struct RosterEntry {
  int id = 0;                  // from 1, in order of first sight
  int cls = 0;                 // detector class
  std::vector<int> track_ids;  // every track that was this individual
  int track_id = -1;           // the current track; -1 while out of sight
  bool has_position = false;
  double north_m = 0, east_m = 0;  // ground position, local frame of the first fix
  double lat_deg = 0, lon_deg = 0;
  double uncertainty_m = 0;
  // Ground speed from its own ground fixes over about speed_window_s (so
  // the drone's motion is not in it); negative until known.
  double ground_speed_mps = -1;
  bool has_heading = false;
  double heading_rad = 0;  // 0 = north, clockwise
  double height_m = 0;     // apparent height (box height x range / focal), 0 unknown
  double first_seen_t = 0, last_seen_t = 0, position_t = 0, heading_t = 0;
  std::map<Pose, FlankRecord> flanks;
  RosterState state = RosterState::kAvailable;
  double cooldown_until = 0;
  bool target = false;  // the controller's current target
  // Another entry this one turned out to be (the appearance check,
  // mission/appearance.h); 0 when none. A merged entry keeps its id (ids are
  // never reused) but is done, out of sight and without a position.
  int merged_into = 0;
  bool HasFlank(Pose p) const { return flanks.count(p) > 0; }
};

class HerdRoster {
 public:
  HerdRoster(const RosterConfig& cfg, const CameraConfig& camera, const PositionErrors& errors);

  // After `scene` took the frame at time t: ties every confirmed track seen
  // in this frame to its entry (a new one, or a re-found one), refreshes
  // positions and headings, and ends cool-downs whose time is up.
  void Update(const TrackedScene& scene, double t);

  // The individual behind a track, or -1 for a track not (yet) rostered.
  int IdOf(int track_id) const;
  const RosterEntry* Find(int id) const;
  const std::vector<RosterEntry>& entries() const { return entries_; }

  // A frame of `flank` of individual `id` was kept, with its quality score.
  void Captured(int id, Pose flank, double quality, double t);
  // Puts `id` on cool-down until t + cooldown_s (a disturbance involved it).
  void CoolDown(int id, double t);
  // Every flank wanted is collected (or the individual was given up).
  void MarkDone(int id);
  void SetTarget(int id);  // -1: none
  // Places an individual directly (a known herd: tests, planning tools);
  // it gets the next id, which is returned. Its track_id must be -1.
  int Insert(RosterEntry e);
  // The appearance check found that `from` is `into` (each followed along
  // earlier merges): `into` takes over `from`'s tracks, flanks, newest
  // position, heading and cool-down, and `from` is left merged (done, out of
  // sight). Refused (false) when they are one entry already, differ in class,
  // or are both in sight now (two animals in one frame are two animals).
  bool Merge(int from, int into);
  // The entry `id` ended up as after merges (itself when never merged).
  int Resolve(int id) const;
  // Entries that are individuals of their own (not merged into another).
  int individuals() const;

  // The ground offset (north, east) of the drone in the roster's frame;
  // false before the first fix.
  bool DronePosition(const Telemetry& tel, double* north_m, double* east_m) const;
  bool has_origin() const { return has_origin_; }
  // Latitude and longitude of a point of the roster's frame; false before
  // the first fix.
  bool ToLatLon(double north_m, double east_m, double* lat_deg, double* lon_deg) const;

  // roster.json: {"individuals": [{id, class, track_ids, state, position
  // {north_m, east_m, lat_deg, lon_deg, uncertainty_m} or null, heading_deg
  // or null, flanks {left: {frames, best_quality}}, last_seen_s, target}],
  // "origin": {lat_deg, lon_deg} or null}.
  Json ToJson() const;
  // Bumped by every change ToJson would show (a writer rewrites on change).
  int64_t version() const { return version_; }

 private:
  RosterEntry* Mutable(int id);
  // The entry a new track `tr` should join, or nullptr.
  RosterEntry* Reassociate(int cls, bool has_pos, double n, double e, double height, double t);
  void ToLocal(double lat, double lon, double* n, double* e) const;

  RosterConfig cfg_;
  CameraConfig camera_;
  PositionErrors errors_;
  std::vector<RosterEntry> entries_;
  std::map<int, int> by_track_;  // track id -> entry id
  // Raw ground fixes of each entry's current track, the newest second of
  // them: its ground speed is their least-squares slope.
  struct Fix {
    double t, n, e;
  };
  std::map<int, std::deque<Fix>> fixes_;
  bool has_origin_ = false;
  double origin_lat_ = 0, origin_lon_ = 0;
  int64_t version_ = 0;
};

}  // namespace doac

#endif  // DOAC_MISSION_HERD_ROSTER_H_
