#include "core/config_schema.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <tuple>

#include "core/closest_name.h"
#include "core/error.h"
#include "core/types.h"

namespace doac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Ranges: [lo, hi], (lo, hi], >= lo.
ConfigRange In(double lo, double hi) { return ConfigRange{lo, hi, false, false}; }
ConfigRange Above(double lo, double hi) { return ConfigRange{lo, hi, true, false}; }

ConfigKey Num(const std::string& path, double def, ConfigRange r, const std::string& unit,
              const std::string& doc) {
  ConfigKey k;
  k.path = path;
  k.type = ConfigType::kNumber;
  k.value = def;
  k.range = r;
  k.unit = unit;
  k.doc = doc;
  return k;
}

ConfigKey Int(const std::string& path, int64_t def, ConfigRange r, const std::string& unit,
              const std::string& doc) {
  ConfigKey k = Num(path, 0, r, unit, doc);
  k.type = ConfigType::kInt;
  k.value = def;
  return k;
}

// A number or whole number without a built-in default (per-name sections).
ConfigKey NumNoDefault(const std::string& path, ConfigType type, ConfigRange r,
                       const std::string& unit, const std::string& doc) {
  ConfigKey k = Num(path, 0, r, unit, doc);
  k.type = type;
  k.value = nullptr;
  return k;
}

ConfigKey Bool(const std::string& path, bool def, const std::string& doc) {
  ConfigKey k;
  k.path = path;
  k.type = ConfigType::kBool;
  k.value = def;
  k.doc = doc;
  return k;
}

ConfigKey Str(const std::string& path, Json def, std::vector<std::string> choices,
              const std::string& doc) {
  ConfigKey k;
  k.path = path;
  k.type = ConfigType::kString;
  k.value = std::move(def);
  k.choices = std::move(choices);
  k.doc = doc;
  return k;
}

ConfigKey List(const std::string& path, ConfigType type, Json def, std::vector<std::string> choices,
               const std::string& doc) {
  ConfigKey k = Str(path, std::move(def), std::move(choices), doc);
  k.type = type;
  return k;
}

std::vector<std::string> PoseNames() {
  std::vector<std::string> out;
  for (Pose p : AllPoses()) out.push_back(PoseName(p));
  return out;
}

// A built-in member of a `*` section, written out in the defaults.
struct Instance {
  std::string section;  // "species"
  std::string name;     // "zebra"
  Json values;          // key -> value, in the order of the section's keys
  std::string doc;      // why these values
};

// Keys that once existed, and what to use instead.
struct Moved {
  std::string path;
  std::string hint;
};

struct Schema {
  std::vector<ConfigSection> sections;
  std::vector<ConfigKey> keys;
  std::vector<Instance> instances;
  std::vector<Moved> moved;
};

Schema Build() {
  Schema s;
  auto sec = [&](const std::string& path, const std::string& doc) {
    s.sections.push_back({path, doc});
  };
  auto key = [&](ConfigKey k) { s.keys.push_back(std::move(k)); };
  const std::string kMps = "m/s", kRps = "rad/s", kM = "m", kS = "s", kPx = "px", kDeg = "deg";

  sec("camera", "Camera intrinsics: distance from box size, the simulator's camera, EXIF.");
  key(Int("camera.width", 3840, In(1, 65536), kPx,
          "native image width (frames of another width are scaled)"));
  key(Int("camera.height", 2160, In(1, 65536), kPx, "native image height"));
  ConfigKey hfov = Num("camera.hfov_deg", 69, ConfigRange{1, 179, true, true}, kDeg,
                       "horizontal field of view; focal px = width/2 / tan(hfov/2)");
  hfov.sim_value = 30.0;  // a zoom lens: see docs/simulator.md
  key(hfov);

  sec("mission",
      "What every mission profile shares. The profile itself is chosen on the "
      "command line (--profile for fly and replay, --policy for sim).");
  key(Str("mission.species", "zebra", {},
          "a name from `species`, or auto (from the detector class name)"));
  key(Str("mission.fallback_species", "zebra", {},
          "what auto uses when no species matches the class name"));
  key(Num("mission.conf_threshold", 0.25, In(0, 1), "",
          "detections below this confidence are "
          "ignored"));
  key(List("mission.classes", ConfigType::kClassList, Json::array(), {},
           "keep only these detector classes, by id ([0, 2]) or name ([zebra]); empty = all"));
  key(List("mission.class_names", ConfigType::kStringList, nullptr, {},
           "the detector's class names by id; front ends fill this in from the model (set it "
           "for traces without names)"));
  key(Str("mission.ego_motion", "commands", {"commands", "telemetry", "none"},
          "what moved the camera between frames (orbit, hover, track): commands, telemetry, or "
          "none for recorded video"));

  sec("mission.capture", "What a usable re-identification picture is (orbit, hover, track).");
  key(Num("mission.capture.min_box_w_px", 500, In(0, 65536), kPx,
          "a capture's box (clipped to the frame) is at least this wide..."));
  key(Num("mission.capture.min_box_h_px", 500, In(0, 65536), kPx,
          "...and this high (reason abs_500x500)"));
  key(Num("mission.capture.min_frame_ratio", 0, In(0, 1), "",
          "also accept min(w,h) >= ratio x min(frame w,h) (reason ratio_threshold); 0 = off"));
  key(Num("mission.capture.size_margin", 0.1, In(0, 1), "",
          "a box must beat the size by this share (detector boxes jitter)"));

  sec("mission.paper",
      "Profile paper: the published evaluation, number for number; the "
      "defaults reproduce the paper.");
  key(Num("mission.paper.lock_iou", 0.3, In(0, 1), "",
          "keep last frame's target when the best IoU is at least this, else the largest box"));
  key(Int("mission.paper.vote_window", 5, In(1, 1000), "frames",
          "majority vote over this many raw poses"));
  key(Int("mission.paper.side_window", 7, In(1, 1000), "frames",
          "frames of \"raw pose is left/right\" kept"));
  key(Int("mission.paper.side_needed", 5, In(1, 1000), "frames",
          "lateral frames in the side window needed to approach (<= side_window)"));
  key(Num("mission.paper.yaw_step", 0.15, In(0, 10), "",
          "unitless yaw of one orient or scan "
          "step"));
  key(Num("mission.paper.forward_step", 0.10, In(0, 10), "",
          "unitless forward command while approaching"));
  key(Num("mission.paper.ratio", 0.1, In(0, 1), "",
          "ratio_threshold: min(w,h) >= ratio x min(frame w,h)"));
  key(Num("mission.paper.abs_px", 500, In(0, 65536), kPx, "abs_500x500: w and h at least this"));
  key(Int("mission.paper.timeout_steps", 300, In(1, 1e9), "steps",
          "timeout_best_effort after this many approach steps"));
  key(Num("mission.paper.yaw_scale", 1.0, In(0, 1000), "",
          "multiplies every yaw command (doac sim: sim.paper_yaw_scale)"));
  key(Num("mission.paper.forward_scale", 1.0, In(0, 1000), "",
          "multiplies every forward command (doac sim: sim.paper_forward_scale)"));

  sec("mission.tracker", "Multi-object tracker (orbit, hover, track): ByteTrack-style.");
  key(Num("mission.tracker.high_conf", 0.5, In(0, 1), "",
          "detections at least this confident go to the first association stage"));
  key(Num("mission.tracker.low_conf", 0.1, In(0, 1), "",
          "weaker ones down to this go to the second stage (<= high_conf)"));
  key(Num("mission.tracker.new_track_conf", 0.6, In(0, 1), "",
          "an unmatched detection this confident starts a track"));
  key(Num("mission.tracker.match_iou", 0.2, In(0, 1), "",
          "minimum IoU between a predicted box and a detection, first stage"));
  key(Num("mission.tracker.low_match_iou", 0.5, In(0, 1), "", "the same, second stage"));
  key(Num("mission.tracker.tentative_iou", 0.3, In(0, 1), "",
          "the same, for tracks not yet confirmed"));
  key(Int("mission.tracker.min_hits", 2, In(1, 1000), "detections",
          "detections before a track is confirmed"));
  key(Int("mission.tracker.max_age", 30, In(0, 100000), "frames",
          "frames a lost track coasts before it is dropped"));
  key(Num("mission.tracker.default_dt", 0.033333, Above(0, 10), kS,
          "seconds between frames when the timestamps do not advance"));

  sec("mission.pose", "Pose fused over each track (orbit, hover, track).");
  key(Num("mission.pose.decay_s", 1.0, Above(0, 3600), kS,
          "a view's weight falls by e every decay_s seconds"));
  key(Num("mission.pose.gate", 0.6, In(0, 1), "",
          "fused probability of a wanted pose needed to approach or capture"));
  key(Num("mission.pose.release", 0.4, In(0, 1), "",
          "while approaching, orient again only below this (<= gate)"));
  key(Int("mission.pose.min_obs", 3, In(0, 1000), "frames",
          "classified frames before the fused pose counts"));
  key(Bool("mission.pose.raw_must_agree", true,
           "a capture also needs the frame's own pose to be wanted"));

  sec("mission.orbit",
      "Profile orbit (SI units, body frame; distances camera to animal, "
      "estimated from the box).");
  key(Num("mission.orbit.standoff_m", 12.0, In(1, 1000), kM,
          "the controller's closest approach to its target (>= safety.min_standoff_m, the hard "
          "floor)"));
  key(Num("mission.orbit.orbit_radius_m", 20.0, Above(0, 5000), kM,
          "circle the target at this distance while orienting (>= standoff_m)"));
  key(Num("mission.orbit.orbit_speed_mps", 1.5, In(0, 30), kMps, "sideways speed while circling"));
  key(Num("mission.orbit.max_forward_mps", 2.0, In(0, 30), kMps,
          "approach speed far from the goal size"));
  key(Num("mission.orbit.min_approach_mps", 0.3, In(0, 30), kMps,
          "approach speed just short of it (<= max_forward_mps)"));
  key(Num("mission.orbit.max_backoff_mps", 1.0, In(0, 30), kMps,
          "reverse speed (inside the standoff)"));
  key(Num("mission.orbit.max_lateral_mps", 2.0, In(0, 30), kMps, "largest sideways speed"));
  key(Num("mission.orbit.max_speed_mps", 3.0, In(0, 30), kMps,
          "horizontal speed, all components together"));
  key(Num("mission.orbit.max_yaw_rate_rps", 0.5, In(0, 10), kRps, "largest yaw rate"));
  key(Num("mission.orbit.yaw_gain", 1.5, In(0, 100), "1/s",
          "rad/s of yaw per rad of bearing error (centring)"));
  key(Num("mission.orbit.range_gain", 0.3, In(0, 100), "1/s",
          "m/s per m of distance error while circling"));
  key(Num("mission.orbit.standoff_gain", 0.5, In(0, 100), "1/s",
          "m/s per m left before the standoff (braking)"));
  key(Num("mission.orbit.slow_zone", 0.5, Above(0, 1), "",
          "approach slows over this share of the box-size gap"));
  key(Num("mission.orbit.approach_alt_m", 14.0, In(0, 10000), kM,
          "with telemetry: descend toward this height while approaching; 0 = off"));
  key(Num("mission.orbit.max_vertical_mps", 1.0, In(0, 20), kMps, "largest vertical speed"));
  key(Num("mission.orbit.vertical_gain", 0.5, In(0, 100), "1/s",
          "m/s of descent per m above approach_alt_m"));
  key(Num("mission.orbit.target_timeout_s", 120, Above(0, 86400), kS,
          "give up on one animal after this long"));
  key(Bool("mission.orbit.capture_on_timeout", true,
           "at the timeout keep a best-effort picture if the flank is seen"));
  key(Num("mission.orbit.lost_timeout_s", 3.0, In(0, 3600), kS,
          "a target out of sight this long is given up"));
  key(Int("mission.orbit.max_captures", 0, In(0, 1e6), "",
          "stop after this many captures; 0 = every animal"));
  key(Num("mission.orbit.search_yaw_rate_rps", 0.2, In(-10, 10), kRps,
          "turn slowly when nothing is tracked"));
  key(Num("mission.orbit.search_climb_mps", 0.0, In(0, 20), kMps,
          "climb while searching (0 = hold altitude)"));
  key(Num("mission.orbit.search_max_alt_m", 40.0, In(0, 10000), kM,
          "...up to this height above ground (needs telemetry)"));
  key(Num("mission.orbit.tilt_margin", 0.05, In(0, 1), "",
          "front/back: neighbour-pose probability margin that picks the side"));
  key(Num("mission.orbit.motion_min_bl_s", 0.2, In(0, 100), "body lengths/s",
          "front/back: else orbit the way the animal walks, if this fast"));
  ConfigKey dir = Int("mission.orbit.default_direction", 1, In(-1, 1), "",
                      "front/back with no clue: +1 orbit right first, -1 left");
  dir.choices = {"1", "-1"};
  key(dir);
  key(Num("mission.orbit.edge_margin_frac", 0.03, In(0, 0.5), "",
          "framing: a capture needs the box this share of the shorter frame side clear of every "
          "edge"));
  key(Num("mission.orbit.frame_fill_max", 0.85, Above(0, 1), "",
          "back off when the box fills more of the frame's width or height"));
  key(Num("mission.orbit.orbit_fill", 0.6, Above(0, 1), "",
          "circle no closer than where the animal fills this share of the frame"));
  key(Int("mission.orbit.flank_frames", 5, In(1, 1000), "frames",
          "capture goals (species.<name>.flanks): candidate frames per flank"));
  key(Num("mission.orbit.flank_frame_interval_s", 0.4, In(0, 3600), kS,
          "between two frames of one burst"));
  key(Num("mission.orbit.flank_burst_s", 4.0, Above(0, 3600), kS,
          "a burst ends this long after its first frame"));

  sec("mission.position",
      "Where the animal stood (ground position from the box, camera and "
      "telemetry): one-sigma errors behind the uncertainty radius.");
  key(Num("mission.position.gps_sigma_m", 2.0, In(0, 1000), kM, "the drone's horizontal position"));
  key(Num("mission.position.altitude_sigma_m", 1.0, In(0, 1000), kM,
          "height above the animal's ground"));
  key(Num("mission.position.pitch_sigma_deg", 1.0, In(0, 90), kDeg, "gimbal pitch"));
  key(Num("mission.position.heading_sigma_deg", 3.0, In(0, 180), kDeg, "compass heading"));
  key(Num("mission.position.box_bottom_sigma_frac", 0.03, In(0, 1), "",
          "box bottom, as a share of the box height"));
  key(Num("mission.position.min_depression_deg", 3, In(0, 90), kDeg,
          "flatter rays give no position"));

  sec("mission.guard", "Disturbance guard (orbit): hold or back off when animals flee.");
  key(Bool("mission.guard.enabled", true, "false turns the guard off"));
  key(Num("mission.guard.flee_bl_s", 1.0, In(0, 100), "body lengths/s",
          "an animal's own speed that counts as fleeing"));
  key(Num("mission.guard.group_fraction", 0.5, In(0, 1), "",
          "the guard also trips when this share of the group flees..."));
  key(Int("mission.guard.min_group", 2, In(1, 10000), "animals",
          "...and the group has at least this many tracked animals"));
  key(Int("mission.guard.min_fleeing", 2, In(1, 10000), "animals",
          "...and at least this many of them flee (one jittering box is no herd in flight)"));
  key(Int("mission.guard.min_track_hits", 5, In(0, 10000), "detections",
          "younger tracks are not judged (velocity not settled)"));
  key(Num("mission.guard.calm_s", 10.0, In(0, 3600), kS,
          "quiet this long before approaching again"));
  key(Str("mission.guard.action", "hold", {"hold", "back_off"},
          "hold (zero velocity) or back_off"));
  key(Num("mission.guard.backoff_mps", 1.0, In(0, 30), kMps, "back_off: reverse at this speed..."));
  key(Num("mission.guard.backoff_s", 3.0, In(0, 3600), kS, "...for this long, then hold"));

  sec("mission.herd",
      "Herd survey (orbit, with GPS telemetry): the roster, opportunistic capture, the "
      "planner of viewpoints and the disturbance back-off (docs/mission.md).");
  key(Bool("mission.herd.enabled", true,
           "plan the whole herd; false: one animal at a time, largest first"));
  key(Num("mission.herd.capture_range_m", 20, Above(0, 1000), kM,
          "slant distance from a viewpoint to its animal"));
  key(Num("mission.herd.max_fill", 0.6, Above(0, 1), "",
          "a tall animal's viewpoint is moved out until it fills at most this share of the "
          "frame's height"));
  key(Num("mission.herd.view_depression_deg", 34, Above(0, 90), kDeg,
          "camera depression at a viewpoint (sets its height) while the camera's pitch is "
          "unknown, or with view_follows_camera off"));
  key(Bool("mission.herd.view_follows_camera", true,
           "the depression at a viewpoint follows the camera's pitch (telemetry, else "
           "vehicle.gimbal_pitch_deg): that pitch below the horizon plus view_below_axis_deg, at "
           "most max_view_depression_deg"));
  key(Num("mission.herd.view_below_axis_deg", 4, In(-45, 45), kDeg,
          "at a viewpoint the animal stands this far below the camera's axis"));
  key(Num("mission.herd.max_view_depression_deg", 41, Above(0, 90), kDeg,
          "steepest view at a viewpoint (a capture is usable up to 45 degrees at the camera)"));
  key(Num("mission.herd.transit_alt_m", 20, Above(0, 10000), kM,
          "height between viewpoints (above every FID with altitude_weight)"));
  key(Num("mission.herd.descend_radius_m", 10, In(0, 1000), kM,
          "leave the transit height this far from the viewpoint"));
  key(Num("mission.herd.stage_m", 20, In(0, 1000), kM,
          "the last run to a viewpoint is flown along its line of sight, descending from the "
          "transit height, so the camera sees where the drone comes down"));
  key(Num("mission.herd.arrive_radius_m", 2.5, In(0, 1000), kM, "at the viewpoint within this"));
  key(Num("mission.herd.transit_speed_mps", 3.0, Above(0, 30), kMps, "speed far from animals"));
  key(Num("mission.herd.near_speed_mps", 1.0, Above(0, 30), kMps,
          "speed within slow_share x an animal's flight-initiation distance"));
  key(Num("mission.herd.slow_share", 1.1, In(0, 100), "",
          "slow down where the disturbance distance to an animal is below this share of its FID"));
  key(Num("mission.herd.vertical_speed_mps", 1.0, Above(0, 20), kMps, "climb and descent"));
  key(Num("mission.herd.settle_s", 4, In(0, 3600), kS, "added to every plan's flight time"));
  key(Num("mission.herd.dwell_s", 15, In(0, 3600), kS,
          "wait this long at a viewpoint for its flank, then plan again"));
  key(Num("mission.herd.sight_s", 4, In(0, 3600), kS,
          "...and only this long without the animal in sight"));
  key(Num("mission.herd.keep_radius_m", 6, In(0, 1000), kM,
          "on the final run and at the viewpoint the plan is kept until its animal moves this "
          "far"));
  key(Num("mission.herd.replan_s", 3, In(0, 3600), kS, "re-score the plan this often"));
  key(Num("mission.herd.switch_gain", 1.3, In(1, 100), "",
          "a new plan must score this many times the current one"));
  key(Num("mission.herd.altitude_weight", 1.5, In(0, 100), "",
          "height above an animal counts this much in the disturbance distance"));
  key(Num("mission.herd.fid_margin", 1.0, In(0, 100), "",
          "plans use species.<name>.flight_initiation_m times this"));
  key(Num("mission.herd.min_fid_share", 0.9, In(0, 10), "",
          "no viewpoint closer than this share of any animal's FID; inside it the drone is "
          "pushed up and away"));
  key(Num("mission.herd.risk_weight_s", 60, In(0, 1e6), kS,
          "seconds of plan cost per unit of disturbance risk"));
  key(Num("mission.herd.flank_tolerance_deg", 22.5, In(0, 180), kDeg,
          "another animal's needed flank counts toward a viewpoint's gain within this"));
  key(Num("mission.herd.heading_age_s", 20, Above(0, 86400), kS,
          "a heading seen this long ago counts e^-1 in the gain"));
  key(Num("mission.herd.position_age_s", 120, Above(0, 86400), kS,
          "positions older than this are not planned on"));
  key(Num("mission.herd.fov_deg", 24, In(0, 360), kDeg,
          "viewing cone in which a viewpoint sees other animals"));
  key(Num("mission.herd.view_offset_deg", 12, In(0, 45), kDeg,
          "each flank's viewpoint is also tried this far round the animal either way"));
  key(Bool("mission.herd.round_any", true,
           "at a viewpoint, circle round the animal to its flank whatever pose it shows (false: "
           "only when it is one pose off)"));
  key(Num("mission.herd.max_overlap_frac", 0.15, In(0, 1), "",
          "opportunistic capture: at most this share of the box covered by another"));
  key(Bool("mission.herd.pounce", true,
           "wait at a watch point outside every FID on the viewpoint's line of sight and go in "
           "only when the flank shows (false: wait at the viewpoint)"));
  key(Num("mission.herd.watch_share", 1.1, In(0, 100), "",
          "the watch point is the lowest point of the line of sight where every animal's "
          "disturbance distance is at least this share of its FID"));
  key(Num("mission.herd.pounce_speed_mps", 3.0, Above(0, 30), kMps,
          "speed down the line of sight from the watch point to the viewpoint and back"));
  key(Num("mission.herd.abort_s", 0.7, In(0, 3600), kS,
          "going in is called off when the flank has not been seen this long"));
  key(Num("mission.herd.pair_bonus", 1.0, In(0, 100), "",
          "a flank whose mirror flank is already captured counts 1 + this in a viewpoint's gain "
          "(a pair identifies the animal)"));
  key(Num("mission.herd.max_run_m", 15.0, In(0, 1000), kM,
          "going in at once on any animal in view that shows a flank it needs, when its "
          "viewpoint on the line of sight is this close and outside min_fid_share of every FID; "
          "0 = only the planned one"));

  sec("mission.roster", "Herd roster (orbit): one entry per individual, across track losses.");
  key(Num("mission.roster.assoc_radius_m", 4.0, In(0, 1000), kM,
          "a new track this close to an out-of-sight individual's last position joins it..."));
  key(Num("mission.roster.assoc_speed_mps", 1.0, In(0, 100), kMps,
          "...plus this much per second it was out of sight"));
  key(Num("mission.roster.max_assoc_gap_s", 60, In(0, 86400), kS,
          "individuals out of sight longer are not re-associated by position"));
  key(Num("mission.roster.size_tolerance", 0.5, In(0, 10), "",
          "apparent heights of a re-found track may differ by this share"));
  key(Num("mission.roster.cooldown_s", 30, In(0, 86400), kS,
          "an individual involved in a disturbance is left alone this long"));
  key(Num("mission.roster.heading_smoothing_s", 1.5, In(0, 3600), kS,
          "time constant of each individual's heading (circular running mean of its poses)"));
  key(Num("mission.roster.position_smoothing", 0.3, Above(0, 1), "",
          "weight of each new ground fix in an individual's position"));

  sec("mission.appearance",
      "On-board appearance check (orbit herd survey): a newly rostered animal's crop is matched "
      "(RootSIFT, off the control thread) against the flight's captures of the same flank, and "
      "a match merges it into the earlier individual.");
  key(Bool("mission.appearance.enabled", false,
           "ask the matcher whether a new individual is one already photographed (off: in the "
           "simulated herd it merged few duplicates for no gain in flanks; notes/issue-23.md)"));
  key(Num("mission.appearance.min_box_px", 150, In(0, 100000), kPx,
          "a question's crop must be at least this big (smaller side)"));
  key(Num("mission.appearance.interval_s", 2.0, In(0, 3600), kS,
          "between two questions about one individual's flank"));
  key(Int("mission.appearance.max_queries", 4, In(0, 1000), "",
          "questions per individual and flank, at most"));
  key(Int("mission.appearance.max_references", 3, In(1, 1000), "",
          "capture crops kept per individual and flank"));
  key(Int("mission.appearance.max_pending", 8, In(1, 1000), "",
          "questions waiting for the matcher; more are dropped"));
  key(Int("mission.appearance.min_inliers", 40, In(4, 100000), "",
          "a match needs this many RANSAC inliers..."));
  key(Num("mission.appearance.min_score", 0.5, In(0, 1), "",
          "...and this calibrated score (identify/matcher.h)"));
  key(Bool("mission.appearance.from_captures", false,
           "ask about the crop of every capture too (off: a third of its merges in the "
           "simulated herd joined two animals)"));
  key(Bool("mission.appearance.from_tracks", true,
           "ask about tracked views that show a flank, before any capture"));

  sec("mission.track",
      "Baseline track (herd tracking); it also uses mission.orbit.standoff_m "
      "and the orbit speed limits.");
  key(Num("mission.track.target_side_px", 500, Above(0, 65536), kPx,
          "mean longest box side to hold (30 tracking, 100 behaviour, 500 re-ID)"));
  key(Num("mission.track.tolerance", 0.25, In(0, 10), "", "no forward motion within +-25 % of it"));
  key(Num("mission.track.centre_band", 0.5, Above(0, 1), "",
          "keep the herd centroid in the centre 50 % of the width"));
  key(Num("mission.track.speed_mps", 1.0, In(0, 30), kMps,
          "forward or backward speed outside the size band"));
  key(Num("mission.track.yaw_gain", 1.0, In(0, 100), "1/s",
          "rad/s per rad of centroid bearing outside the band"));

  sec("species",
      "Species: size (for distance from box size) and the views that show the "
      "surface of interest. A section for a built-in changes only the keys it names; "
      "a new name adds a species (default surfaces: left and right).");
  sec("species.*", "One species.");
  key(NumNoDefault("species.*.body_length_m", ConfigType::kNumber, Above(0, 100), kM,
                   "nose to rump, the long side of a lateral view"));
  key(NumNoDefault("species.*.body_height_m", ConfigType::kNumber, Above(0, 100), kM,
                   "ground to the top of the back (giraffe: the head)"));
  key(NumNoDefault("species.*.body_width_m", ConfigType::kNumber, Above(0, 100), kM,
                   "simulator only: body width"));
  key(NumNoDefault("species.*.class_id", ConfigType::kInt, In(0, 10000), "",
                   "simulator only: the class id its simulated detections carry"));
  key(List("species.*.surfaces", ConfigType::kStringList, nullptr, PoseNames(),
           "the poses that show the surface of interest"));
  key(List("species.*.class_names", ConfigType::kStringList, nullptr, {},
           "detector class names that mean this species (a class name containing one matches, "
           "case-insensitive)"));
  key(NumNoDefault("species.*.flight_initiation_m", ConfigType::kNumber, In(0, 1000), kM,
                   "the herd planner keeps the drone's disturbance distance outside this (zebra "
                   "25, giraffe 30, wild_dog 35, elephant 40)"));
  key(List("species.*.flanks", ConfigType::kStringList, nullptr, PoseNames(),
           "capture goals per individual: one burst per flank ([] = one picture of any surface)"));
  const Json lateral = Json::array({"left", "right"});
  s.instances.push_back({"species", "zebra",
                         Json{{"body_length_m", 2.5},
                              {"body_height_m", 1.4},
                              {"surfaces", lateral},
                              {"class_names", {"zebra"}},
                              {"flanks", lateral}},
                         "flank stripes"});
  s.instances.push_back({"species", "giraffe",
                         Json{{"body_length_m", 3.5},
                              {"body_height_m", 5.0},
                              {"surfaces", lateral},
                              {"class_names", {"giraffe"}},
                              {"flanks", lateral}},
                         "coat patches on flank and neck"});
  s.instances.push_back({"species", "tiger",
                         Json{{"body_length_m", 2.5},
                              {"body_height_m", 1.0},
                              {"surfaces", lateral},
                              {"class_names", {"tiger"}},
                              {"flanks", lateral}},
                         "flank stripes"});
  s.instances.push_back({"species", "elephant",
                         Json{{"body_length_m", 6.0},
                              {"body_height_m", 3.0},
                              {"surfaces", {"front", "front-left", "left", "right", "front-right"}},
                              {"class_names", {"elephant"}},
                              {"flanks", Json::array()}},
                         "ear outlines: notches, tears"});
  s.instances.push_back({"species", "wild_dog",
                         Json{{"body_length_m", 1.1},
                              {"body_height_m", 0.7},
                              {"surfaces", lateral},
                              {"class_names", {"wild_dog", "wild dog", "painted"}},
                              {"flanks", lateral}},
                         "coat patches"});

  sec("capture_quality",
      "Quality score of a capture (docs/export.md): ranks the frames of one "
      "individual and flank. score = size * sharpness * pose * edge * overlap.");
  key(Num("capture_quality.full_size_px", 500, Above(0, 65536), kPx,
          "a box this big (shorter side) scores 1 on size"));
  key(Num("capture_quality.sharpness_half", 100, Above(0, 1e9), "",
          "Laplacian variance (crop scaled to 256 px) scoring 0.5"));
  key(Num("capture_quality.edge_penalty", 0.5, In(0, 1), "",
          "factor for a box touching the frame edge"));
  key(Num("capture_quality.edge_margin_px", 2, In(0, 65536), kPx,
          "\"touching\": within this of the edge"));

  sec("export", "doac export (docs/export.md). Flags --location-id, --species, --best win.");
  key(Str("export.location_id", "", {}, "Encounter.locationID"));
  key(Int("export.frames_per_flank", 3, In(1, 1000), "frames",
          "best K frames per individual and flank, by quality score"));
  key(Str("export.bbox_source", "doac", {},
          "Encounter.mediaAssetN.bboxSource when a record names no detector"));
  key(Str("export.species_override", "", {},
          "an entry of export.species for every capture; \"\" = by detector class"));
  sec("export.species", "Detector class name (lower case, _ for space and -) to Wildbook's names.");
  sec("export.species.*", "One class.");
  key(Str("export.species.*.genus", nullptr, {}, "Wildbook genus"));
  key(Str("export.species.*.specific_epithet", nullptr, {}, "Wildbook specific epithet"));
  key(Str("export.species.*.animal_type", nullptr, {}, "Wildbook animal type"));
  for (const auto& [cls, g, e, t] :
       std::vector<std::tuple<const char*, const char*, const char*, const char*>>{
           {"zebra", "Equus", "quagga", "zebra_plains"},
           {"plains_zebra", "Equus", "quagga", "zebra_plains"},
           {"grevys_zebra", "Equus", "grevyi", "zebra_grevys"},
           {"giraffe", "Giraffa", "reticulata", "giraffe_reticulated"},
           {"reticulated_giraffe", "Giraffa", "reticulata", "giraffe_reticulated"},
           {"masai_giraffe", "Giraffa", "tippelskirchi", "giraffe_masai"},
           {"wild_dog", "Lycaon", "pictus", "wild_dog"},
           {"onager", "Equus", "hemionus", "onager"}}) {
    s.instances.push_back({"export.species", cls,
                           Json{{"genus", g}, {"specific_epithet", e}, {"animal_type", t}}, ""});
  }

  sec("safety", "Flight limits, enforced on every command to every vehicle (docs/flight.md).");
  key(Num("safety.max_speed_mps", 3.0, Above(0, 50), kMps, "horizontal speed"));
  key(Num("safety.max_vertical_mps", 1.0, Above(0, 20), kMps, "vertical speed"));
  key(Num("safety.max_yaw_rate_rps", 0.6, Above(0, 10), kRps, "yaw rate"));
  key(Num("safety.min_alt_m", 8.0, In(0, 10000), kM,
          "altitude band above take-off: no descending at the floor..."));
  key(Num("safety.max_alt_m", 60.0, Above(0, 10000), kM, "...no climbing at the ceiling"));
  key(Num("safety.geofence_radius_m", 300.0, Above(0, 100000), kM,
          "around home; at the edge only inward motion"));
  key(Num("safety.min_standoff_m", 10.0, In(0, 1000), kM,
          "no velocity toward an animal closer than this (the hard floor)"));
  key(Num("safety.perception_timeout_s", 0.5, Above(0, 60), kS,
          "no fresh perception this long: hover"));
  key(Num("safety.heartbeat_timeout_s", 1.5, Above(0, 60), kS,
          "no vehicle heartbeat this long: hover, mission paused, link reported lost"));
  key(Num("safety.battery_reserve_frac", 0.2, In(0, 1), "",
          "battery below this: the failsafe's battery_action"));
  key(Str("safety.battery_action", "return", {"return", "land", "hover"},
          "what low battery does: return, land or hover"));
  key(Num("safety.battery_critical_frac", 0.1, In(0, 1), "",
          "battery below this: land, whatever battery_action says (latched)"));

  sec("vehicle", "The MAVLink link to a PX4 / ArduPilot vehicle (docs/flight.md).");
  key(Int("vehicle.sysid", 255, In(1, 255), "", "doac's MAVLink system id (a ground station)"));
  key(Int("vehicle.compid", 190, In(1, 255), "", "doac's MAVLink component id"));
  key(Num("vehicle.setpoint_hz", 20, In(10, 100), "Hz",
          "setpoint stream rate (autopilots need >= 10 Hz)"));
  key(Num("vehicle.setpoint_timeout_s", 0.5, Above(0, 10), kS,
          "a command not refreshed this long becomes zero velocity"));
  key(Num("vehicle.command_timeout_s", 1.5, Above(0, 60), kS,
          "wait for COMMAND_ACK (three attempts)"));
  key(Num("vehicle.takeoff_climb_mps", 1.0, Above(0, 10), kMps,
          "PX4: offboard climb speed for --takeoff"));
  key(Str("vehicle.frame", "body_offset_ned", {"body_offset_ned", "body_ned"},
          "MAVLink frame of velocity setpoints"));
  ConfigKey gimbal = Num("vehicle.gimbal_pitch_deg", -90, In(-90, 0), kDeg,
                         "camera mount angle (0 horizon, -90 nadir): set it to yours");
  gimbal.sim_value = -30.0;
  key(gimbal);

  sec("vehicle.anafi",
      "A Parrot Anafi over ARSDK (doac fly --vehicle anafi:HOST; "
      "docs/flight.md). Its link timeout is safety.heartbeat_timeout_s, its "
      "camera mount vehicle.gimbal_pitch_deg.");
  key(Str("vehicle.anafi.controller_name", "doac", {}, "controller name shown by the drone"));
  key(Int("vehicle.anafi.d2c_port", 0, In(0, 65535), "", "doac's UDP receive port (0: any free)"));
  key(Num("vehicle.anafi.pcmd_hz", 20, In(10, 50), "Hz", "PCMD stream rate"));
  key(Num("vehicle.anafi.setpoint_timeout_s", 0.5, Above(0, 10), kS,
          "older setpoints become a zero PCMD"));
  key(Num("vehicle.anafi.connect_timeout_s", 5, Above(0, 300), kS,
          "discovery, and waiting for the settings"));
  key(Num("vehicle.anafi.takeoff_timeout_s", 30, Above(0, 600), kS,
          "TakeOff until hovering at --takeoff"));
  key(Num("vehicle.anafi.command_timeout_s", 3, Above(0, 300), kS,
          "Landing / NavigateHome until the drone reports it"));
  key(Num("vehicle.anafi.drag_per_s", 0.45, Above(0, 10), "1/s",
          "airframe drag of the tilt-to-speed model (0.45: ~15 m/s at 35 deg)"));
  key(Num("vehicle.anafi.max_tilt_deg", 0, In(0, 90), kDeg,
          "> 0: set on the drone at connection; 0 keeps the drone's own"));
  key(Num("vehicle.anafi.max_vertical_speed_mps", 0, In(0, 20), kMps,
          "> 0: set on the drone at connection; 0 keeps the drone's own"));
  key(Num("vehicle.anafi.max_rotation_speed_dps", 0, In(0, 360), "deg/s",
          "> 0: set on the drone at connection; 0 keeps the drone's own"));
  key(Num("vehicle.anafi.ack_timeout_s", 0.15, Above(0, 10), kS,
          "resend an unacknowledged frame after this long"));
  key(Int("vehicle.anafi.max_retries", 5, In(0, 1000), "",
          "resends before giving a frame up (the emergency buffer: forever)"));

  sec("vehicle.wildbridge",
      "A DJI drone through the WildBridge app on its remote controller (doac fly --vehicle "
      "wildbridge:HOST; docs/flight.md). Its link timeout is safety.heartbeat_timeout_s, its "
      "camera mount (until telemetry has the gimbal) vehicle.gimbal_pitch_deg.");
  key(Int("vehicle.wildbridge.telemetry_port", 0, In(0, 65535), "",
          "the app's telemetry TCP port (0: the one GET /config names, 8081)"));
  key(Num("vehicle.wildbridge.stick_hz", 20, In(5, 50), "Hz", "virtual-stick stream rate"));
  key(Num("vehicle.wildbridge.stick_horizontal_mps", 5, Above(0, 30), kMps,
          "forward / lateral speed the aircraft flies at full stick (its speed level)"));
  key(Num("vehicle.wildbridge.stick_vertical_mps", 3, Above(0, 10), kMps,
          "climb / descent rate at full throttle stick"));
  key(Num("vehicle.wildbridge.stick_yaw_rate_dps", 60, Above(0, 360), "deg/s",
          "yaw rate at full yaw stick"));
  key(Num("vehicle.wildbridge.stick_limit", 1.0, Above(0, 1), "",
          "|stick| is clamped to this (the app's own Python client uses 0.3)"));
  key(Num("vehicle.wildbridge.setpoint_timeout_s", 0.5, Above(0, 10), kS,
          "older setpoints become a zero stick"));
  key(Num("vehicle.wildbridge.http_timeout_s", 1.0, Above(0, 30), kS,
          "one command: connect, send, reply"));
  key(Num("vehicle.wildbridge.connect_timeout_s", 5, Above(0, 300), kS,
          "probe, and waiting for telemetry with a position"));
  key(Num("vehicle.wildbridge.takeoff_timeout_s", 30, Above(0, 600), kS,
          "/send/takeoff until airborne above takeoff_done_alt_m"));
  key(Num("vehicle.wildbridge.command_timeout_s", 5, Above(0, 300), kS,
          "land / RTH / virtual stick until telemetry shows it (a reply proves nothing)"));
  key(Num("vehicle.wildbridge.takeoff_done_alt_m", 1.0, Above(0, 20), kM,
          "the app's auto take-off is done above this height (DJI hovers about 1.2 m up)"));
  key(Int("vehicle.wildbridge.max_line_bytes", 1048576, In(1024, 1 << 30), "bytes",
          "a longer telemetry line is refused and its bytes dropped"));
  key(Str("vehicle.wildbridge.safety_token", "", {},
          "X-Safety-Token sent with every command (newer app builds; empty: none, doac is the "
          "pilot computer)"));
  key(Str("vehicle.wildbridge.guardian_action", "hover", {"hover", "return"},
          "what the stick guardian does after zeroing the sticks when doac dies"));
  key(Int("vehicle.wildbridge.discovery_port", 30000, In(1, 65535), "",
          "UDP port of the app's discovery (wildbridge:auto)"));
  key(Str("vehicle.wildbridge.discovery_target", "255.255.255.255", {},
          "where wildbridge:auto sends DISCOVER_WILDBRIDGE (a broadcast address or one host)"));
  key(Num("vehicle.wildbridge.discovery_timeout_s", 3, Above(0, 60), kS,
          "wildbridge:auto waits this long for an answer"));

  sec("sim",
      "Closed-loop simulator (doac sim, sim-vehicle, fly --vehicle sim; "
      "docs/simulator.md). Scenarios overlay this section.");
  key(Num("sim.duration_s", 120, Above(0, 86400), kS, "flight seconds per episode"));
  key(Num("sim.fps", 30, In(1, 240), "Hz", "camera / controller rate"));
  key(Num("sim.appearance_latency_s", 0.5, In(0, 3600), kS,
          "the appearance check's verdicts reach the controller this long after each question "
          "(mission.appearance; fixed, so that runs repeat)"));
  key(Bool("sim.restart_when_done", false,
           "true: a finished controller (paper: first capture) starts afresh; false: it hovers"));
  key(Num("sim.paper_yaw_scale", 2.0, In(0, 100), kRps,
          "rad/s of one unit of the paper's yaw (0.15 -> 0.3 rad/s)"));
  key(Num("sim.paper_forward_scale", 20.0, In(0, 1000), kMps,
          "m/s of one unit of the paper's forward (0.10 -> 2 m/s)"));
  key(Int("sim.seed", 1, In(0, 2147483647), "", "world seed of doac fly --vehicle sim"));
  key(Int("sim.population_seed", 1, In(0, 2147483647), "",
          "who the animals are (their coats), whatever the episode seed: missions with one "
          "population seed meet the same individuals"));
  ConfigKey herd = List("sim.herd", ConfigType::kTableList,
                        Json::array({Json{{"species", "zebra"}, {"count", 12}}}), {},
                        "the animals: a list of {species, count}");
  key(herd);
  key(Str("sim.herd[].species", "zebra", {}, "a species name (species.<name> and built-ins)"));
  key(Int("sim.herd[].count", 1, In(0, 1000), "animals", "how many"));
  key(Num("sim.herd_spread_m", 15.0, In(0, 10000), kM, "animals within this radius of the centre"));
  key(Num("sim.herd_distance_m", 0.0, In(-100000, 100000), kM, "herd centre north of home"));
  key(Int("sim.bushes", 0, In(0, 10000), "", "bushes (occlusion)"));
  key(Num("sim.bush_spread_m", 25.0, In(0, 100000), kM, "bushes within this radius"));

  sec("sim.origin", "Where home is (GPS in EXIF and telemetry).");
  key(Num("sim.origin.lat_deg", 0.29, In(-85, 85), kDeg, "latitude (near Mpala, Kenya)"));
  key(Num("sim.origin.lon_deg", 36.90, In(-180, 180), kDeg, "longitude"));
  key(Num("sim.origin.alt_m", 1800, In(-500, 9000), kM, "altitude above sea level"));

  sec("sim.drone", "The simulated airframe.");
  key(Num("sim.drone.start_distance_m", 30, In(0, 10000), kM,
          "start south of the herd centre, nose toward it"));
  key(Num("sim.drone.start_alt_m", 15, In(0, 10000), kM, "start height above ground"));
  key(Num("sim.drone.tau_s", 0.4, Above(0, 100), kS, "first-order velocity response"));
  key(Num("sim.drone.max_accel_mps2", 4, Above(0, 100), "m/s^2", "acceleration limit"));
  key(Num("sim.drone.max_speed_mps", 12, Above(0, 100), kMps, "airframe limit, before safety"));
  key(Num("sim.drone.max_vertical_mps", 3, Above(0, 50), kMps, "airframe vertical limit"));
  key(Num("sim.drone.max_yaw_rate_rps", 1.75, Above(0, 20), kRps, "airframe yaw-rate limit"));
  key(Num("sim.drone.endurance_s", 1500, Above(0, 1e6), kS, "hover endurance on a full battery"));
  key(Num("sim.drone.drag_power", 0.01, In(0, 10), "1/(m/s)^2",
          "extra drain per (m/s)^2, relative to hover"));
  key(Num("sim.drone.gust_sigma_mps", 0.3, In(0, 50), kMps,
          "wind gusts not rejected by the autopilot"));
  key(Num("sim.drone.gust_tau_s", 2, Above(0, 1000), kS, "gust correlation time"));

  sec("sim.behaviour", "Herd behaviour (rates per second).");
  key(Num("sim.behaviour.heading_noise_rps", 0.15, In(0, 10), kRps,
          "random walk of heading while grazing"));
  key(Num("sim.behaviour.turn_rate_per_s", 0.05, In(0, 100), "1/s",
          "larger re-orientations while grazing"));
  key(Num("sim.behaviour.walk_rate_per_s", 0.01, In(0, 100), "1/s", "the herd starts walking"));
  key(Num("sim.behaviour.walk_speed_mps", 1.0, In(0, 50), kMps, "walking speed"));
  key(Num("sim.behaviour.walk_duration_s", 20.0, In(0, 86400), kS, "how long a walk lasts"));
  key(Num("sim.behaviour.vigilance_rate_per_s", 0.02, In(0, 100), "1/s", "spontaneous head-up"));
  key(Num("sim.behaviour.vigilance_duration_s", 6.0, In(0, 86400), kS, "how long vigilance lasts"));
  key(Num("sim.behaviour.flee_duration_s", 8.0, In(0, 86400), kS, "how long a flight lasts"));
  key(Num("sim.behaviour.contagion", 0.5, In(0, 1), "",
          "chance a herd mate within 15 m joins a flight"));
  key(Num("sim.behaviour.altitude_weight", 1.5, In(0, 100), "",
          "altitude counts this much in the threat distance"));
  key(Num("sim.behaviour.flee_scale", 1.0, In(0, 1000), "",
          "multiplies every species' flee rate (skittish > 1)"));
  key(Num("sim.behaviour.fid_scale", 1.0, In(0, 1000), "",
          "multiplies every flight-initiation distance"));

  sec("sim.perception", "What the simulated detector and pose classifier report.");
  key(Num("sim.perception.detector_input_px", 640, Above(0, 65536), kPx,
          "boxes are scaled by this / frame width"));
  key(Num("sim.perception.det_half_px", 20, In(0, 10000), kPx,
          "min side (detector px) detected with half of det_p_max"));
  key(Num("sim.perception.det_slope_px", 4, Above(0, 10000), kPx, "width of that step"));
  key(Num("sim.perception.det_p_max", 0.97, In(0, 1), "", "detection probability of big boxes"));
  key(Num("sim.perception.jitter_frac", 0.03, In(0, 1), "",
          "box edge noise, share of the box side"));
  key(Num("sim.perception.fp_rate", 0.02, In(0, 1000), "1/frame", "false positives per frame"));
  key(Num("sim.perception.pose_accuracy", 0.75, In(0, 1), "", "pose accuracy on good views"));
  key(Num("sim.perception.pose_neighbour", 0.18, In(0, 1), "",
          "errors to a neighbouring pose (both together)"));
  key(Num("sim.perception.steep_start_deg", 35, In(0, 90), kDeg,
          "lateral views blur from here..."));
  key(Num("sim.perception.steep_full_deg", 75, In(0, 90), kDeg,
          "...to fully ambiguous here (>= steep_start_deg)"));
  key(Num("sim.perception.pose_resample_p", 0.35, In(0, 1), "",
          "per frame: chance of a fresh classifier error"));
  key(Int("sim.perception.latency_frames", 3, In(0, 1000), "frames",
          "frames between exposure and controller"));

  sec("sim.usable", "Ground truth: what counts as a usable re-identification picture.");
  key(Num("sim.usable.flank_tolerance_deg", 22.5, In(0, 180), kDeg,
          "relative azimuth within this of +-90"));
  key(Num("sim.usable.min_box_w_px", 500, In(0, 65536), kPx, "true (unjittered) box width"));
  key(Num("sim.usable.min_box_h_px", 500, In(0, 65536), kPx, "true box height"));
  key(Num("sim.usable.min_visible_frac", 0.9, In(0, 1), "", "share not occluded"));
  key(Num("sim.usable.max_depression_deg", 45, In(0, 90), kDeg, "camera depression at most"));
  key(Bool("sim.usable.allow_truncated", false, "a box cut by the frame edge counts"));

  sec("sim.species",
      "Flight behaviour per species, overriding the built-ins (zebra, giraffe, "
      "onager, wild_dog, gazelle).");
  sec("sim.species.*", "One species.");
  key(NumNoDefault("sim.species.*.flight_initiation_m", ConfigType::kNumber, In(0, 10000), kM,
                   "distance at which it may flee"));
  key(NumNoDefault("sim.species.*.flee_rate_per_s", ConfigType::kNumber, In(0, 1000), "1/s",
                   "flee hazard at that distance"));
  key(NumNoDefault("sim.species.*.flee_speed_mps", ConfigType::kNumber, In(0, 100), kMps,
                   "flight speed"));
  key(NumNoDefault("sim.species.*.graze_speed_mps", ConfigType::kNumber, In(0, 100), kMps,
                   "grazing speed"));

  s.moved = {
      {"mission.profile",
       "no longer read from the configuration: choose the profile with --profile (fly, replay) "
       "or --policy (sim)"},
      {"vehicle.heartbeat_timeout_s", "is now safety.heartbeat_timeout_s"},
      {"sim.drone.gimbal_pitch_deg", "is now vehicle.gimbal_pitch_deg"},
      {"vehicle.anafi.link_timeout_s", "is now safety.heartbeat_timeout_s"},
      {"vehicle.anafi.gimbal_pitch_deg", "is now vehicle.gimbal_pitch_deg"},
  };
  return s;
}

const Schema& TheSchema() {
  static const Schema* s = new Schema(Build());
  return *s;
}

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t dot = path.find('.', start);
    out.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return out;
    start = dot + 1;
  }
}

// Does the concrete `path` match `pattern` (same components, `*` = any)?
bool Matches(const std::string& pattern, const std::string& path) {
  const auto p = Split(pattern), c = Split(path);
  if (p.size() != c.size()) return false;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] != "*" && p[i] != c[i]) return false;
  }
  return true;
}

// The schema key at pattern path `pattern` exactly.
const ConfigKey* KeyAt(const std::string& pattern) {
  for (const ConfigKey& k : TheSchema().keys) {
    if (k.path == pattern) return &k;
  }
  return nullptr;
}

bool SectionAt(const std::string& pattern) {
  for (const ConfigSection& s : TheSchema().sections) {
    if (s.path == pattern) return true;
  }
  // Items of a list of tables are sections too.
  const ConfigKey* k = pattern.size() > 2 && pattern.compare(pattern.size() - 2, 2, "[]") == 0
                           ? KeyAt(pattern.substr(0, pattern.size() - 2))
                           : nullptr;
  return k && k->type == ConfigType::kTableList;
}

std::string Join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

// Shortest text that reads back as the same double.
std::string FormatNumber(double v) {
  char buf[64];
  if (std::fabs(v) >= 1e-4 && std::fabs(v) < 1e15) {
    for (int decimals = 0; decimals <= 17; ++decimals) {
      std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
      if (std::strtod(buf, nullptr) == v) return buf;
    }
  }
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string Describe(const Json& v) {
  if (v.is_number_float()) return FormatNumber(v.get<double>());
  return v.dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string Quoted(const std::vector<std::string>& choices) {
  std::string s;
  for (size_t i = 0; i < choices.size(); ++i) {
    s += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  }
  return s;
}

void Fail(const std::string& origin, const std::string& msg) {
  throw Error(origin.empty() ? msg : origin + ": " + msg);
}

void CheckObject(const Json& node, const std::string& pattern, const std::string& concrete,
                 const std::string& origin);

// Every concrete name the schema offers at the depth of `typed`, with the
// `*` filled in from `typed`: what "did you mean" picks from.
std::vector<std::string> Candidates(const std::string& typed) {
  const auto t = Split(typed);
  std::vector<std::string> out;
  auto add = [&](const std::string& pattern) {
    const auto p = Split(pattern);
    if (p.size() != t.size()) return;
    std::string c;
    for (size_t i = 0; i < p.size(); ++i) c = Join(c, p[i] == "*" ? t[i] : p[i]);
    out.push_back(c);
  };
  for (const ConfigSection& s : TheSchema().sections) add(s.path);
  for (const ConfigKey& k : TheSchema().keys) add(k.path);
  return out;
}

// The first leaf under an unknown section, so that a typo in the section
// name ("saftey.max_speed_mps") is matched as a whole path.
std::string FirstLeaf(const Json& v, const std::string& here) {
  if (!v.is_object() || v.empty()) return here;
  return FirstLeaf(v.begin().value(), here + "." + v.begin().key());
}

void Unknown(const std::string& here, const Json& value, const std::string& origin) {
  for (const Moved& m : TheSchema().moved) {
    if (Matches(m.path, here)) Fail(origin, here + " " + m.hint);
  }
  const std::string leaf = FirstLeaf(value, here);
  std::string best = ClosestName(leaf, Candidates(leaf));
  std::string msg = "unknown key " + leaf;
  if (best.empty() && leaf != here) {
    best = ClosestName(here, Candidates(here));
    msg = "unknown section " + here;
  }
  if (!best.empty()) msg += " (did you mean " + best + "?)";
  Fail(origin, msg);
}

void CheckNumber(const Json& v, const ConfigKey& k, const std::string& concrete,
                 const std::string& origin) {
  const bool whole = k.type == ConfigType::kInt;
  if (whole ? !v.is_number_integer() : !v.is_number()) {
    Fail(origin, concrete + ": expected " + (whole ? "a whole number" : "a number") + ", got " +
                     Describe(v));
  }
  const double x = v.get<double>();
  if (!std::isfinite(x) || !k.range.Contains(x)) {
    Fail(origin, concrete + ": " + Describe(v) + " is out of range " + k.range.ToString() +
                     (k.unit.empty() ? "" : " " + k.unit));
  }
  if (whole && !k.choices.empty()) {
    bool ok = false;
    for (const std::string& c : k.choices) ok = ok || std::to_string(v.get<int64_t>()) == c;
    if (!ok) Fail(origin, concrete + ": expected " + Quoted(k.choices) + ", got " + Describe(v));
  }
}

void CheckString(const Json& v, const ConfigKey& k, const std::string& concrete,
                 const std::string& origin) {
  if (!v.is_string()) Fail(origin, concrete + ": expected a string, got " + Describe(v));
  if (k.choices.empty()) return;
  const std::string s = v.get<std::string>();
  for (const std::string& c : k.choices) {
    if (c == s) return;
  }
  std::string msg = concrete + ": expected " + Quoted(k.choices) + ", got " + v.dump();
  const std::string best = ClosestName(s, k.choices);
  if (!best.empty()) msg += " (did you mean " + best + "?)";
  Fail(origin, msg);
}

void CheckValue(const Json& v, const ConfigKey& k, const std::string& concrete,
                const std::string& origin) {
  if (v.is_null()) return;  // null means "the default"
  switch (k.type) {
    case ConfigType::kNumber:
    case ConfigType::kInt:
      CheckNumber(v, k, concrete, origin);
      return;
    case ConfigType::kBool:
      if (!v.is_boolean()) Fail(origin, concrete + ": expected true or false, got " + Describe(v));
      return;
    case ConfigType::kString:
      CheckString(v, k, concrete, origin);
      return;
    case ConfigType::kStringList:
      if (!v.is_array()) Fail(origin, concrete + ": expected a list of strings, got " + v.dump());
      for (const Json& e : v) CheckString(e, k, concrete, origin);
      return;
    case ConfigType::kClassList:
      if (!v.is_array()) Fail(origin, concrete + ": expected a list of class ids or names");
      for (const Json& e : v) {
        if (!e.is_string() &&
            !(e.is_number_integer() && e.get<int64_t>() >= 0 && e.get<int64_t>() <= 1000000)) {
          Fail(origin, concrete + ": expected class ids (0, 1, ...) or names, got " + e.dump());
        }
      }
      return;
    case ConfigType::kTableList:
      if (!v.is_array()) Fail(origin, concrete + ": expected a list of mappings, got " + v.dump());
      for (size_t i = 0; i < v.size(); ++i) {
        const std::string item = concrete + "[" + std::to_string(i) + "]";
        if (!v[i].is_object()) Fail(origin, item + ": expected a mapping, got " + v[i].dump());
        CheckObject(v[i], k.path + "[]", item, origin);
      }
      return;
  }
}

void CheckObject(const Json& node, const std::string& pattern, const std::string& concrete,
                 const std::string& origin) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = it.key();
    const std::string here = Join(concrete, name);
    // A name given exactly wins over `*`.
    for (const std::string& p : {Join(pattern, name), Join(pattern, "*")}) {
      if (const ConfigKey* k = KeyAt(p)) {
        CheckValue(it.value(), *k, here, origin);
        goto next;
      }
      if (SectionAt(p)) {
        if (it.value().is_null()) goto next;
        if (!it.value().is_object()) {
          Fail(origin, here + ": expected a section (mapping), got " + Describe(it.value()));
        }
        CheckObject(it.value(), p, here, origin);
        goto next;
      }
    }
    Unknown(here, it.value(), origin);
  next:;
  }
}

// The effective value of a concrete key: set, else the default.
double Effective(const Json& config, const std::string& path) {
  const Json* node = &config;
  for (const std::string& part : Split(path)) {
    if (!node->is_object() || !node->contains(part)) {
      node = nullptr;
      break;
    }
    node = &(*node)[part];
  }
  if (node && node->is_number()) return node->get<double>();
  const ConfigKey* k = FindConfigKey(path);
  if (!k || !k->value.is_number()) throw Error("config schema: no numeric default for " + path);
  return k->value.get<double>();
}

// ----- Output: YAML and Markdown.

bool PlainScalar(const std::string& s) {
  if (s.empty() || s == "true" || s == "false" || s == "null" || s == "~") return false;
  if (!(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

std::string YamlValue(const Json& v, const ConfigKey& key);

std::string YamlFlow(const Json& v) {
  if (v.is_array()) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + YamlFlow(v[i]);
    return s + "]";
  }
  if (v.is_object()) {
    std::string s = "{";
    bool first = true;
    for (auto it = v.begin(); it != v.end(); ++it) {
      s += (first ? "" : ", ") + it.key() + ": " + YamlFlow(it.value());
      first = false;
    }
    return s + "}";
  }
  if (v.is_string()) return PlainScalar(v.get<std::string>()) ? v.get<std::string>() : v.dump();
  if (v.is_number_float()) return FormatNumber(v.get<double>());
  return v.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// Numbers of type kNumber always show a decimal point (3.0), whole numbers
// never; the items of a list of tables keep the order their keys are declared in.
std::string YamlValue(const Json& v, const ConfigKey& key) {
  if (key.type == ConfigType::kNumber && v.is_number()) {
    std::string s = FormatNumber(v.get<double>());
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  if (key.type == ConfigType::kTableList && v.is_array()) {
    const std::string prefix = key.path + "[].";
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) {
      s += i ? ", {" : "{";
      bool first = true;
      for (const ConfigKey& k : TheSchema().keys) {
        if (k.path.compare(0, prefix.size(), prefix) != 0) continue;
        const std::string field = k.path.substr(prefix.size());
        if (!v[i].is_object() || !v[i].contains(field)) continue;
        s += (first ? "" : ", ") + field + ": " + YamlValue(v[i][field], k);
        first = false;
      }
      s += "}";
    }
    return s + "]";
  }
  return YamlFlow(v);
}

std::string KeyLine(const std::string& indent, const std::string& name, const std::string& value,
                    const std::string& comment) {
  std::string line = indent + name + ": " + value;
  if (comment.empty()) return line + "\n";
  if (line.size() < 32) line.resize(32, ' ');
  return line + "  # " + comment + "\n";
}

std::string KeyComment(const ConfigKey& k) {
  std::string info = k.unit;
  const std::string range =
      k.type == ConfigType::kNumber || k.type == ConfigType::kInt ? k.range.ToString() : "";
  if (!range.empty()) info += (info.empty() ? "in " : " in ") + range;
  return k.doc + (info.empty() ? "" : "; " + info);
}

// `text` as comment lines of at most 90 columns.
std::string CommentBlock(const std::string& indent, const std::string& text) {
  std::string out, line;
  size_t start = 0;
  while (start < text.size()) {
    size_t sp = text.find(' ', start);
    if (sp == std::string::npos) sp = text.size();
    const std::string word = text.substr(start, sp - start);
    if (!line.empty() && indent.size() + 2 + line.size() + 1 + word.size() > 90) {
      out += indent + "# " + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    start = sp + 1;
  }
  if (!line.empty()) out += indent + "# " + line + "\n";
  return out;
}

std::string Indent(size_t depth) { return std::string(2 * depth, ' '); }

// Keys directly inside section pattern `sec`, in declaration order.
std::vector<const ConfigKey*> KeysIn(const std::string& sec) {
  std::vector<const ConfigKey*> out;
  const size_t n = Split(sec).size();
  for (const ConfigKey& k : TheSchema().keys) {
    if (k.path.find("[]") != std::string::npos) continue;
    const auto parts = Split(k.path);
    if (parts.size() == n + 1 && k.path.compare(0, sec.size() + 1, sec + ".") == 0) {
      out.push_back(&k);
    }
  }
  return out;
}

std::string Last(const std::string& path) { return Split(path).back(); }

}  // namespace

bool ConfigRange::Contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string ConfigRange::ToString() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
           (hi_open ? ")" : "]");
  }
  if (has_lo) return (lo_open ? "> " : ">= ") + FormatNumber(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + FormatNumber(hi);
  return "";
}

const std::vector<ConfigSection>& ConfigSections() { return TheSchema().sections; }
const std::vector<ConfigKey>& ConfigKeys() { return TheSchema().keys; }

const ConfigKey* FindConfigKey(const std::string& path) {
  for (const ConfigKey& k : TheSchema().keys) {
    if (k.path == path) return &k;
  }
  for (const ConfigKey& k : TheSchema().keys) {
    if (Matches(k.path, path)) return &k;
  }
  return nullptr;
}

bool IsConfigPath(const std::string& path) {
  if (FindConfigKey(path)) return true;
  for (const ConfigSection& s : TheSchema().sections) {
    if (s.path == path || Matches(s.path, path)) return true;
  }
  return false;
}

Json DefaultConfig() {
  Json out = Json::object();
  for (const ConfigKey& k : TheSchema().keys) {
    if (k.value.is_null() || k.path.find('*') != std::string::npos ||
        k.path.find("[]") != std::string::npos) {
      continue;
    }
    Json* node = &out;
    for (const std::string& part : Split(k.path)) node = &(*node)[part];
    *node = k.value;
  }
  for (const Instance& i : TheSchema().instances) {
    Json* node = &out;
    for (const std::string& part : Split(i.section)) node = &(*node)[part];
    (*node)[i.name] = i.values;
  }
  return out;
}

std::string DefaultConfigYaml() {
  std::string y =
      "# doac default configuration, written by `doac config --dump-defaults` from the\n"
      "# schema in src/core/config_schema.cc (a test keeps them equal). Every key is\n"
      "# optional: a missing key takes the default written here, so copy only what\n"
      "# you change. Unknown keys and values out of range are refused. Override\n"
      "# single keys on the command line with --set mission.orbit.standoff_m=13.\n"
      "# After each key: what it means; unit in allowed range. Reference: docs/config.md.\n";
  const auto& sections = TheSchema().sections;
  for (size_t si = 0; si < sections.size(); ++si) {
    const ConfigSection& s = sections[si];
    const auto parts = Split(s.path);
    const size_t depth = parts.size() - 1;
    if (parts.back() == "*") {
      const std::string parent = s.path.substr(0, s.path.size() - 2);
      for (const Instance& i : TheSchema().instances) {
        if (i.section != parent) continue;
        y += Indent(depth) + i.name + ":" + (i.doc.empty() ? "" : "  # " + i.doc) + "\n";
        for (const ConfigKey* k : KeysIn(s.path)) {
          if (!i.values.contains(Last(k->path))) continue;
          y +=
              KeyLine(Indent(depth + 1), Last(k->path), YamlValue(i.values[Last(k->path)], *k), "");
        }
      }
      continue;
    }
    // A section that holds only `*` members and has no built-in ones: a note.
    const bool only_members = KeysIn(s.path).empty() && si + 1 < sections.size() &&
                              sections[si + 1].path == s.path + ".*" && [&] {
                                for (const Instance& i : TheSchema().instances) {
                                  if (i.section == s.path) return false;
                                }
                                return true;
                              }();
    if (only_members) {
      std::string names;
      for (const ConfigKey* k : KeysIn(s.path + ".*")) {
        names += (names.empty() ? "" : ", ") + Last(k->path);
      }
      y += "\n" + CommentBlock(Indent(depth), s.doc) + Indent(depth) + "# " + parts.back() +
           ": {<name>: {" + names + "}}\n";
      ++si;
      continue;
    }
    y += "\n" + CommentBlock(Indent(depth), s.doc);
    y += Indent(depth) + parts.back() + ":\n";
    for (const ConfigKey* k : KeysIn(s.path)) {
      if (k->value.is_null()) {
        y += Indent(depth + 1) + "# " + Last(k->path) + ": " + KeyComment(*k) + "\n";
      } else if (!k->sim_value.is_null()) {
        y += KeyLine(Indent(depth + 1), "# " + Last(k->path), YamlValue(k->value, *k),
                     KeyComment(*k) + "; doac sim: " + YamlValue(k->sim_value, *k));
      } else {
        y += KeyLine(Indent(depth + 1), Last(k->path), YamlValue(k->value, *k), KeyComment(*k));
      }
    }
  }
  return y;
}

std::string ConfigMarkdown() {
  auto type_name = [](const ConfigKey& k) -> std::string {
    switch (k.type) {
      case ConfigType::kNumber:
        return "number";
      case ConfigType::kInt:
        return "integer";
      case ConfigType::kBool:
        return "bool";
      case ConfigType::kString:
        return "string";
      case ConfigType::kStringList:
        return "list of strings";
      case ConfigType::kClassList:
        return "list of ids or names";
      case ConfigType::kTableList:
        return "list of mappings";
    }
    return "";
  };
  auto cell = [](std::string s) {
    std::string out;
    for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  std::string md;
  for (const ConfigSection& s : TheSchema().sections) {
    std::string title = s.path;
    for (size_t p; (p = title.find('*')) != std::string::npos;) title.replace(p, 1, "<name>");
    md += "### `" + title + "`\n\n" + cell(s.doc) + "\n\n";
    std::vector<const ConfigKey*> keys = KeysIn(s.path);
    // List items appear under their list key's section.
    std::vector<const ConfigKey*> items;
    for (const ConfigKey* k : KeysIn(s.path)) {
      if (k->type != ConfigType::kTableList) continue;
      for (const ConfigKey& i : TheSchema().keys) {
        if (i.path.compare(0, k->path.size() + 3, k->path + "[].") == 0) items.push_back(&i);
      }
    }
    if (!keys.empty() || !items.empty()) {
      md += "| key | type | default | allowed | unit | meaning |\n|---|---|---|---|---|---|\n";
      auto row = [&](const ConfigKey* k, const std::string& name) {
        std::string allowed = k->range.ToString();
        if (!k->choices.empty()) {
          allowed.clear();
          for (const std::string& c : k->choices) {
            allowed += (allowed.empty() ? "" : ", ") + ("`" + c + "`");
          }
        }
        if (k->type != ConfigType::kNumber && k->type != ConfigType::kInt && k->choices.empty()) {
          allowed = "";
        }
        std::string def = k->value.is_null() ? "" : "`" + YamlValue(k->value, *k) + "`";
        if (!k->sim_value.is_null()) def += " (doac sim: `" + YamlValue(k->sim_value, *k) + "`)";
        md += "| `" + name + "` | " + type_name(*k) + " | " + cell(def) + " | " + cell(allowed) +
              " | " + cell(k->unit) + " | " + cell(k->doc) + " |\n";
      };
      for (const ConfigKey* k : KeysIn(s.path)) row(k, Last(k->path));
      for (const ConfigKey* k : items) {
        row(k, k->path.substr(s.path.size() + 1));
      }
      md += "\n";
    }
    if (Split(s.path).back() == "*") {
      const std::string parent = s.path.substr(0, s.path.size() - 2);
      std::vector<const Instance*> inst;
      for (const Instance& i : TheSchema().instances) {
        if (i.section == parent) inst.push_back(&i);
      }
      if (!inst.empty()) {
        md += "Built in:\n\n| name |";
        std::vector<std::string> cols;
        for (const ConfigKey* k : KeysIn(s.path)) {
          bool used = false;
          for (const Instance* i : inst) used = used || i->values.contains(Last(k->path));
          if (used) cols.push_back(Last(k->path));
        }
        for (const std::string& c : cols) md += " " + c + " |";
        md += " why |\n|---|";
        for (size_t c = 0; c < cols.size(); ++c) md += "---|";
        md += "---|\n";
        for (const Instance* i : inst) {
          md += "| `" + i->name + "` |";
          for (const std::string& c : cols) {
            md += " " + (i->values.contains(c) ? cell(YamlFlow(i->values[c])) : "") + " |";
          }
          md += " " + cell(i->doc) + " |\n";
        }
        md += "\n";
      }
    }
  }
  md += "Keys that moved (refused with this hint):\n\n";
  for (const Moved& m : TheSchema().moved) md += "- " + m.path + " " + m.hint + ".\n";
  return md;
}

void CheckConfigLayer(const Json& layer, const std::string& origin) {
  if (layer.is_null()) return;
  if (!layer.is_object()) Fail(origin, "top level must be a mapping of sections");
  CheckObject(layer, "", "", origin);
}

void CheckConfigRelations(const Json& config) {
  struct Rel {
    const char* a;
    const char* op;  // "<", "<="
    const char* b;
    const char* says;
  };
  static const Rel kRelations[] = {
      {"safety.min_alt_m", "<", "safety.max_alt_m", "must be below"},
      {"safety.battery_critical_frac", "<=", "safety.battery_reserve_frac", "must not exceed"},
      {"safety.min_standoff_m", "<=", "mission.orbit.standoff_m", "must not exceed"},
      {"mission.orbit.standoff_m", "<=", "mission.orbit.orbit_radius_m", "must not exceed"},
      {"mission.orbit.min_approach_mps", "<=", "mission.orbit.max_forward_mps", "must not exceed"},
      {"mission.paper.side_needed", "<=", "mission.paper.side_window", "must not exceed"},
      {"mission.pose.release", "<=", "mission.pose.gate", "must not exceed"},
      {"mission.tracker.low_conf", "<=", "mission.tracker.high_conf", "must not exceed"},
      {"sim.perception.steep_start_deg", "<=", "sim.perception.steep_full_deg", "must not exceed"},
  };
  for (const Rel& r : kRelations) {
    const double a = Effective(config, r.a), b = Effective(config, r.b);
    const bool ok = std::string(r.op) == "<" ? a < b : a <= b;
    if (!ok) {
      throw Error(std::string(r.a) + " (" + FormatNumber(a) + ") " + r.says + " " + r.b + " (" +
                  FormatNumber(b) + ")");
    }
  }
}

Json LoadConfig(const std::string& path, const std::vector<std::string>& overrides) {
  Json cfg = Json::object();
  if (!path.empty()) {
    cfg = LoadConfigFile(path);
    CheckConfigLayer(cfg, path);
  }
  for (const std::string& o : overrides) {
    Json layer = Json::object();
    ApplyOverride(&layer, o);
    CheckConfigLayer(layer, "--set " + o);
    ApplyOverride(&cfg, o);
  }
  try {
    CheckConfigRelations(cfg);
  } catch (const Error& e) {
    const std::string where = path.empty() ? "--set" : overrides.empty() ? path : path + " + --set";
    throw Error(where + ": " + e.what());
  }
  return cfg;
}

}  // namespace doac
