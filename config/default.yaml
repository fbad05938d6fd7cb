# doac default configuration, written by `doac config --dump-defaults` from the
# schema in src/core/config_schema.cc (a test keeps them equal). Every key is
# optional: a missing key takes the default written here, so copy only what
# you change. Unknown keys and values out of range are refused. Override
# single keys on the command line with --set mission.orbit.standoff_m=13.
# After each key: what it means; unit in allowed range. Reference: docs/config.md.

# Camera intrinsics: distance from box size, the simulator's camera, EXIF.
camera:
  width: 3840                     # native image width (frames of another width are scaled); px in [1, 65536]
  height: 2160                    # native image height; px in [1, 65536]
  # hfov_deg: 69.0                # horizontal field of view; focal px = width/2 / tan(hfov/2); deg in (1, 179); doac sim: 30.0

# What every mission profile shares. The profile itself is chosen on the command line
# (--profile for fly and replay, --policy for sim).
mission:
  species: zebra                  # a name from `species`, or auto (from the detector class name)
  fallback_species: zebra         # what auto uses when no species matches the class name
  conf_threshold: 0.25            # detections below this confidence are ignored; in [0, 1]
  classes: []                     # keep only these detector classes, by id ([0, 2]) or name ([zebra]); empty = all
  # class_names: the detector's class names by id; front ends fill this in from the model (set it for traces without names)
  ego_motion: commands            # what moved the camera between frames (orbit, hover, track): commands, telemetry, or none for recorded video

  # What a usable re-identification picture is (orbit, hover, track).
  capture:
    min_box_w_px: 500.0           # a capture's box (clipped to the frame) is at least this wide...; px in [0, 65536]
    min_box_h_px: 500.0           # ...and this high (reason abs_500x500); px in [0, 65536]
    min_frame_ratio: 0.0          # also accept min(w,h) >= ratio x min(frame w,h) (reason ratio_threshold); 0 = off; in [0, 1]
    size_margin: 0.1              # a box must beat the size by this share (detector boxes jitter); in [0, 1]

  # Profile paper: the published evaluation, number for number; the defaults reproduce the
  # paper.
  paper:
    lock_iou: 0.3                 # keep last frame's target when the best IoU is at least this, else the largest box; in [0, 1]
    vote_window: 5                # majority vote over this many raw poses; frames in [1, 1000]
    side_window: 7                # frames of "raw pose is left/right" kept; frames in [1, 1000]
    side_needed: 5                # lateral frames in the side window needed to approach (<= side_window); frames in [1, 1000]
    yaw_step: 0.15                # unitless yaw of one orient or scan step; in [0, 10]
    forward_step: 0.1             # unitless forward command while approaching; in [0, 10]
    ratio: 0.1                    # ratio_threshold: min(w,h) >= ratio x min(frame w,h); in [0, 1]
    abs_px: 500.0                 # abs_500x500: w and h at least this; px in [0, 65536]
    timeout_steps: 300            # timeout_best_effort after this many approach steps; steps in [1, 1000000000]
    yaw_scale: 1.0                # multiplies every yaw command (doac sim: sim.paper_yaw_scale); in [0, 1000]
    forward_scale: 1.0            # multiplies every forward command (doac sim: sim.paper_forward_scale); in [0, 1000]

  # Multi-object tracker (orbit, hover, track): ByteTrack-style.
  tracker:
    high_conf: 0.5                # detections at least this confident go to the first association stage; in [0, 1]
    low_conf: 0.1                 # weaker ones down to this go to the second stage (<= high_conf); in [0, 1]
    new_track_conf: 0.6           # an unmatched detection this confident starts a track; in [0, 1]
    match_iou: 0.2                # minimum IoU between a predicted box and a detection, first stage; in [0, 1]
    low_match_iou: 0.5            # the same, second stage; in [0, 1]
    tentative_iou: 0.3            # the same, for tracks not yet confirmed; in [0, 1]
    min_hits: 2                   # detections before a track is confirmed; detections in [1, 1000]
    max_age: 30                   # frames a lost track coasts before it is dropped; frames in [0, 100000]
    default_dt: 0.033333          # seconds between frames when the timestamps do not advance; s in (0, 10]

  # Pose fused over each track (orbit, hover, track).
  pose:
    decay_s: 1.0                  # a view's weight falls by e every decay_s seconds; s in (0, 3600]
    gate: 0.6                     # fused probability of a wanted pose needed to approach or capture; in [0, 1]
    release: 0.4                  # while approaching, orient again only below this (<= gate); in [0, 1]
    min_obs: 3                    # classified frames before the fused pose counts; frames in [0, 1000]
    raw_must_agree: true          # a capture also needs the frame's own pose to be wanted

  # Profile orbit (SI units, body frame; distances camera to animal, estimated from the
  # box).
  orbit:
    standoff_m: 12.0              # the controller's closest approach to its target (>= safety.min_standoff_m, the hard floor); m in [1, 1000]
    orbit_radius_m: 20.0          # circle the target at this distance while orienting (>= standoff_m); m in (0, 5000]
    orbit_speed_mps: 1.5          # sideways speed while circling; m/s in [0, 30]
    max_forward_mps: 2.0          # approach speed far from the goal size; m/s in [0, 30]
    min_approach_mps: 0.3         # approach speed just short of it (<= max_forward_mps); m/s in [0, 30]
    max_backoff_mps: 1.0          # reverse speed (inside the standoff); m/s in [0, 30]
    max_lateral_mps: 2.0          # largest sideways speed; m/s in [0, 30]
    max_speed_mps: 3.0            # horizontal speed, all components together; m/s in [0, 30]
    max_yaw_rate_rps: 0.5         # largest yaw rate; rad/s in [0, 10]
    yaw_gain: 1.5                 # rad/s of yaw per rad of bearing error (centring); 1/s in [0, 100]
    range_gain: 0.3               # m/s per m of distance error while circling; 1/s in [0, 100]
    standoff_gain: 0.5            # m/s per m left before the standoff (braking); 1/s in [0, 100]
    slow_zone: 0.5                # approach slows over this share of the box-size gap; in (0, 1]
    approach_alt_m: 14.0          # with telemetry: descend toward this height while approaching; 0 = off; m in [0, 10000]
    max_vertical_mps: 1.0         # largest vertical speed; m/s in [0, 20]
    vertical_gain: 0.5            # m/s of descent per m above approach_alt_m; 1/s in [0, 100]
    target_timeout_s: 120.0       # give up on one animal after this long; s in (0, 86400]
    capture_on_timeout: true      # at the timeout keep a best-effort picture if the flank is seen
    lost_timeout_s: 3.0           # a target out of sight this long is given up; s in [0, 3600]
    max_captures: 0               # stop after this many captures; 0 = every animal; in [0, 1000000]
    search_yaw_rate_rps: 0.2      # turn slowly when nothing is tracked; rad/s in [-10, 10]
    search_climb_mps: 0.0         # climb while searching (0 = hold altitude); m/s in [0, 20]
    search_max_alt_m: 40.0        # ...up to this height above ground (needs telemetry); m in [0, 10000]
    tilt_margin: 0.05             # front/back: neighbour-pose probability margin that picks the side; in [0, 1]
    motion_min_bl_s: 0.2          # front/back: else orbit the way the animal walks, if this fast; body lengths/s in [0, 100]
    default_direction: 1          # front/back with no clue: +1 orbit right first, -1 left; in [-1, 1]
    edge_margin_frac: 0.03        # framing: a capture needs the box this share of the shorter frame side clear of every edge; in [0, 0.5]
    frame_fill_max: 0.85          # back off when the box fills more of the frame's width or height; in (0, 1]
    orbit_fill: 0.6               # circle no closer than where the animal fills this share of the frame; in (0, 1]
    flank_frames: 5               # capture goals (species.<name>.flanks): candidate frames per flank; frames in [1, 1000]
    flank_frame_interval_s: 0.4   # between two frames of one burst; s in [0, 3600]
    flank_burst_s: 4.0            # a burst ends this long after its first frame; s in (0, 3600]

  # Where the animal stood (ground position from the box, camera and telemetry): one-sigma
  # errors behind the uncertainty radius.
  position:
    gps_sigma_m: 2.0              # the drone's horizontal position; m in [0, 1000]
    altitude_sigma_m: 1.0         # height above the animal's ground; m in [0, 1000]
    pitch_sigma_deg: 1.0          # gimbal pitch; deg in [0, 90]
    heading_sigma_deg: 3.0        # compass heading; deg in [0, 180]
    box_bottom_sigma_frac: 0.03   # box bottom, as a share of the box height; in [0, 1]
    min_depression_deg: 3.0       # flatter rays give no position; deg in [0, 90]

  # Disturbance guard (orbit): hold or back off when animals flee.
  guard:
    enabled: true                 # false turns the guard off
    flee_bl_s: 1.0                # an animal's own speed that counts as fleeing; body lengths/s in [0, 100]
    group_fraction: 0.5           # the guard also trips when this share of the group flees...; in [0, 1]
    min_group: 2                  # ...and the group has at least this many tracked animals; animals in [1, 10000]
    min_fleeing: 2                # ...and at least this many of them flee (one jittering box is no herd in flight); animals in [1, 10000]
    min_track_hits: 5             # younger tracks are not judged (velocity not settled); detections in [0, 10000]
    calm_s: 10.0                  # quiet this long before approaching again; s in [0, 3600]
    action: hold                  # hold (zero velocity) or back_off
    backoff_mps: 1.0              # back_off: reverse at this speed...; m/s in [0, 30]
    backoff_s: 3.0                # ...for this long, then hold; s in [0, 3600]

  # Herd survey (orbit, with GPS telemetry): the roster, opportunistic capture, the
  # planner of viewpoints and the disturbance back-off (docs/mission.md).
  herd:
    enabled: true                 # plan the whole herd; false: one animal at a time, largest first
    capture_range_m: 20.0         # slant distance from a viewpoint to its animal; m in (0, 1000]
    max_fill: 0.6                 # a tall animal's viewpoint is moved out until it fills at most this share of the frame's height; in (0, 1]
    view_depression_deg: 34.0     # camera depression at a viewpoint (sets its height) while the camera's pitch is unknown, or with view_follows_camera off; deg in (0, 90]
    view_follows_camera: true     # the depression at a viewpoint follows the camera's pitch (telemetry, else vehicle.gimbal_pitch_deg): that pitch below the horizon plus view_below_axis_deg, at most max_view_depression_deg
    view_below_axis_deg: 4.0      # at a viewpoint the animal stands this far below the camera's axis; deg in [-45, 45]
    max_view_depression_deg: 41.0  # steepest view at a viewpoint (a capture is usable up to 45 degrees at the camera); deg in (0, 90]
    transit_alt_m: 20.0           # height between viewpoints (above every FID with altitude_weight); m in (0, 10000]
    descend_radius_m: 10.0        # leave the transit height this far from the viewpoint; m in [0, 1000]
    stage_m: 20.0                 # the last run to a viewpoint is flown along its line of sight, descending from the transit height, so the camera sees where the drone comes down; m in [0, 1000]
    arrive_radius_m: 2.5          # at the viewpoint within this; m in [0, 1000]
    transit_speed_mps: 3.0        # speed far from animals; m/s in (0, 30]
    near_speed_mps: 1.0           # speed within slow_share x an animal's flight-initiation distance; m/s in (0, 30]
    slow_share: 1.1               # slow down where the disturbance distance to an animal is below this share of its FID; in [0, 100]
    vertical_speed_mps: 1.0       # climb and descent; m/s in (0, 20]
    settle_s: 4.0                 # added to every plan's flight time; s in [0, 3600]
    dwell_s: 15.0                 # wait this long at a viewpoint for its flank, then plan again; s in [0, 3600]
    sight_s: 4.0                  # ...and only this long without the animal in sight; s in [0, 3600]
    keep_radius_m: 6.0            # on the final run and at the viewpoint the plan is kept until its animal moves this far; m in [0, 1000]
    replan_s: 3.0                 # re-score the plan this often; s in [0, 3600]
    switch_gain: 1.3              # a new plan must score this many times the current one; in [1, 100]
    altitude_weight: 1.5          # height above an animal counts this much in the disturbance distance; in [0, 100]
    fid_margin: 1.0               # plans use species.<name>.flight_initiation_m times this; in [0, 100]
    min_fid_share: 0.9            # no viewpoint closer than this share of any animal's FID; inside it the drone is pushed up and away; in [0, 10]
    risk_weight_s: 60.0           # seconds of plan cost per unit of disturbance risk; s in [0, 1000000]
    flank_tolerance_deg: 22.5     # another animal's needed flank counts toward a viewpoint's gain within this; deg in [0, 180]
    heading_age_s: 20.0           # a heading seen this long ago counts e^-1 in the gain; s in (0, 86400]
    position_age_s: 120.0         # positions older than this are not planned on; s in (0, 86400]
    fov_deg: 24.0                 # viewing cone in which a viewpoint sees other animals; deg in [0, 360]
    view_offset_deg: 12.0         # each flank's viewpoint is also tried this far round the animal either way; deg in [0, 45]
    round_any: true               # at a viewpoint, circle round the animal to its flank whatever pose it shows (false: only when it is one pose off)
    max_overlap_frac: 0.15        # opportunistic capture: at most this share of the box covered by another; in [0, 1]
    pounce: true                  # wait at a watch point outside every FID on the viewpoint's line of sight and go in only when the flank shows (false: wait at the viewpoint)
    watch_share: 1.1              # the watch point is the lowest point of the line of sight where every animal's disturbance distance is at least this share of its FID; in [0, 100]
    pounce_speed_mps: 3.0         # speed down the line of sight from the watch point to the viewpoint and back; m/s in (0, 30]
    abort_s: 0.7                  # going in is called off when the flank has not been seen this long; s in [0, 3600]
    pair_bonus: 1.0               # a flank whose mirror flank is already captured counts 1 + this in a viewpoint's gain (a pair identifies the animal); in [0, 100]
    max_run_m: 15.0               # going in at once on any animal in view that shows a flank it needs, when its viewpoint on the line of sight is this close and outside min_fid_share of every FID; 0 = only the planned one; m in [0, 1000]

  # Herd roster (orbit): one entry per individual, across track losses.
  roster:
    assoc_radius_m: 4.0           # a new track this close to an out-of-sight individual's last position joins it...; m in [0, 1000]
    assoc_speed_mps: 1.0          # ...plus this much per second it was out of sight; m/s in [0, 100]
    max_assoc_gap_s: 60.0         # individuals out of sight longer are not re-associated by position; s in [0, 86400]
    size_tolerance: 0.5           # apparent heights of a re-found track may differ by this share; in [0, 10]
    cooldown_s: 30.0              # an individual involved in a disturbance is left alone this long; s in [0, 86400]
    heading_smoothing_s: 1.5      # time constant of each individual's heading (circular running mean of its poses); s in [0, 3600]
    position_smoothing: 0.3       # weight of each new ground fix in an individual's position; in (0, 1]

  # On-board appearance check (orbit herd survey): a newly rostered animal's crop is
  # matched (RootSIFT, off the control thread) against the flight's captures of the same
  # flank, and a match merges it into the earlier individual.
  appearance:
    enabled: false                # ask the matcher whether a new individual is one already photographed (off: in the simulated herd it merged few duplicates for no gain in flanks; notes/issue-23.md)
    min_box_px: 150.0             # a question's crop must be at least this big (smaller side); px in [0, 100000]
    interval_s: 2.0               # between two questions about one individual's flank; s in [0, 3600]
    max_queries: 4                # questions per individual and flank, at most; in [0, 1000]
    max_references: 3             # capture crops kept per individual and flank; in [1, 1000]
    max_pending: 8                # questions waiting for the matcher; more are dropped; in [1, 1000]
    min_inliers: 40               # a match needs this many RANSAC inliers...; in [4, 100000]
    min_score: 0.5                # ...and this calibrated score (identify/matcher.h); in [0, 1]
    from_captures: false          # ask about the crop of every capture too (off: a third of its merges in the simulated herd joined two animals)
    from_tracks: true             # ask about tracked views that show a flank, before any capture

  # Baseline track (herd tracking); it also uses mission.orbit.standoff_m and the orbit
  # speed limits.
  track:
    target_side_px: 500.0         # mean longest box side to hold (30 tracking, 100 behaviour, 500 re-ID); px in (0, 65536]
    tolerance: 0.25               # no forward motion within +-25 % of it; in [0, 10]
    centre_band: 0.5              # keep the herd centroid in the centre 50 % of the width; in (0, 1]
    speed_mps: 1.0                # forward or backward speed outside the size band; m/s in [0, 30]
    yaw_gain: 1.0                 # rad/s per rad of centroid bearing outside the band; 1/s in [0, 100]

# Species: size (for distance from box size) and the views that show the surface of
# interest. A section for a built-in changes only the keys it names; a new name adds a
# species (default surfaces: left and right).
species:
  zebra:  # flank stripes
    body_length_m: 2.5
    body_height_m: 1.4
    surfaces: [left, right]
    class_names: [zebra]
    flanks: [left, right]
  giraffe:  # coat patches on flank and neck
    body_length_m: 3.5
    body_height_m: 5.0
    surfaces: [left, right]
    class_names: [giraffe]
    flanks: [left, right]
  tiger:  # flank stripes
    body_length_m: 2.5
    body_height_m: 1.0
    surfaces: [left, right]
    class_names: [tiger]
    flanks: [left, right]
  elephant:  # ear outlines: notches, tears
    body_length_m: 6.0
    body_height_m: 3.0
    surfaces: [front, front-left, left, right, front-right]
    class_names: [elephant]
    flanks: []
  wild_dog:  # coat patches
    body_length_m: 1.1
    body_height_m: 0.7
    surfaces: [left, right]
    class_names: [wild_dog, "wild dog", painted]
    flanks: [left, right]

# Quality score of a capture (docs/export.md): ranks the frames of one individual and
# flank. score = size * sharpness * pose * edge * overlap.
capture_quality:
  full_size_px: 500.0             # a box this big (shorter side) scores 1 on size; px in (0, 65536]
  sharpness_half: 100.0           # Laplacian variance (crop scaled to 256 px) scoring 0.5; in (0, 1000000000]
  edge_penalty: 0.5               # factor for a box touching the frame edge; in [0, 1]
  edge_margin_px: 2.0             # "touching": within this of the edge; px in [0, 65536]

# doac export (docs/export.md). Flags --location-id, --species, --best win.
export:
  location_id: ""                 # Encounter.locationID
  frames_per_flank: 3             # best K frames per individual and flank, by quality score; frames in [1, 1000]
  bbox_source: doac               # Encounter.mediaAssetN.bboxSource when a record names no detector
  species_override: ""            # an entry of export.species for every capture; "" = by detector class

  # Detector class name (lower case, _ for space and -) to Wildbook's names.
  species:
    zebra:
      genus: Equus
      specific_epithet: quagga
      animal_type: zebra_plains
    plains_zebra:
      genus: Equus
      specific_epithet: quagga
      animal_type: zebra_plains
    grevys_zebra:
      genus: Equus
      specific_epithet: grevyi
      animal_type: zebra_grevys
    giraffe:
      genus: Giraffa
      specific_epithet: reticulata
      animal_type: giraffe_reticulated
    reticulated_giraffe:
      genus: Giraffa
      specific_epithet: reticulata
      animal_type: giraffe_reticulated
    masai_giraffe:
      genus: Giraffa
      specific_epithet: tippelskirchi
      animal_type: giraffe_masai
    wild_dog:
      genus: Lycaon
      specific_epithet: pictus
      animal_type: wild_dog
    onager:
      genus: Equus
      specific_epithet: hemionus
      animal_type: onager

# Flight limits, enforced on every command to every vehicle (docs/flight.md).
safety:
  max_speed_mps: 3.0              # horizontal speed; m/s in (0, 50]
  max_vertical_mps: 1.0           # vertical speed; m/s in (0, 20]
  max_yaw_rate_rps: 0.6           # yaw rate; rad/s in (0, 10]
  min_alt_m: 8.0                  # altitude band above take-off: no descending at the floor...; m in [0, 10000]
  max_alt_m: 60.0                 # ...no climbing at the ceiling; m in (0, 10000]
  geofence_radius_m: 300.0        # around home; at the edge only inward motion; m in (0, 100000]
  min_standoff_m: 10.0            # no velocity toward an animal closer than this (the hard floor); m in [0, 1000]
  perception_timeout_s: 0.5       # no fresh perception this long: hover; s in (0, 60]
  heartbeat_timeout_s: 1.5        # no vehicle heartbeat this long: hover, mission paused, link reported lost; s in (0, 60]
  battery_reserve_frac: 0.2       # battery below this: the failsafe's battery_action; in [0, 1]
  battery_action: return          # what low battery does: return, land or hover
  battery_critical_frac: 0.1      # battery below this: land, whatever battery_action says (latched); in [0, 1]

# The MAVLink link to a PX4 / ArduPilot vehicle (docs/flight.md).
vehicle:
  sysid: 255                      # doac's MAVLink system id (a ground station); in [1, 255]
  compid: 190                     # doac's MAVLink component id; in [1, 255]
  setpoint_hz: 20.0               # setpoint stream rate (autopilots need >= 10 Hz); Hz in [10, 100]
  setpoint_timeout_s: 0.5         # a command not refreshed this long becomes zero velocity; s in (0, 10]
  command_timeout_s: 1.5          # wait for COMMAND_ACK (three attempts); s in (0, 60]
  takeoff_climb_mps: 1.0          # PX4: offboard climb speed for --takeoff; m/s in (0, 10]
  frame: body_offset_ned          # MAVLink frame of velocity setpoints
  # gimbal_pitch_deg: -90.0       # camera mount angle (0 horizon, -90 nadir): set it to yours; deg in [-90, 0]; doac sim: -30.0

  # A Parrot Anafi over ARSDK (doac fly --vehicle anafi:HOST; docs/flight.md). Its link
  # timeout is safety.heartbeat_timeout_s, its camera mount vehicle.gimbal_pitch_deg.
  anafi:
    controller_name: doac         # controller name shown by the drone
    d2c_port: 0                   # doac's UDP receive port (0: any free); in [0, 65535]
    pcmd_hz: 20.0                 # PCMD stream rate; Hz in [10, 50]
    setpoint_timeout_s: 0.5       # older setpoints become a zero PCMD; s in (0, 10]
    connect_timeout_s: 5.0        # discovery, and waiting for the settings; s in (0, 300]
    takeoff_timeout_s: 30.0       # TakeOff until hovering at --takeoff; s in (0, 600]
    command_timeout_s: 3.0        # Landing / NavigateHome until the drone reports it; s in (0, 300]
    drag_per_s: 0.45              # airframe drag of the tilt-to-speed model (0.45: ~15 m/s at 35 deg); 1/s in (0, 10]
    max_tilt_deg: 0.0             # > 0: set on the drone at connection; 0 keeps the drone's own; deg in [0, 90]
    max_vertical_speed_mps: 0.0   # > 0: set on the drone at connection; 0 keeps the drone's own; m/s in [0, 20]
    max_rotation_speed_dps: 0.0   # > 0: set on the drone at connection; 0 keeps the drone's own; deg/s in [0, 360]
    ack_timeout_s: 0.15           # resend an unacknowledged frame after this long; s in (0, 10]
    max_retries: 5                # resends before giving a frame up (the emergency buffer: forever); in [0, 1000]

  # A DJI drone through the WildBridge app on its remote controller (doac fly --vehicle
  # wildbridge:HOST; docs/flight.md). Its link timeout is safety.heartbeat_timeout_s, its
  # camera mount (until telemetry has the gimbal) vehicle.gimbal_pitch_deg.
  wildbridge:
    telemetry_port: 0             # the app's telemetry TCP port (0: the one GET /config names, 8081); in [0, 65535]
    stick_hz: 20.0                # virtual-stick stream rate; Hz in [5, 50]
    stick_horizontal_mps: 5.0     # forward / lateral speed the aircraft flies at full stick (its speed level); m/s in (0, 30]
    stick_vertical_mps: 3.0       # climb / descent rate at full throttle stick; m/s in (0, 10]
    stick_yaw_rate_dps: 60.0      # yaw rate at full yaw stick; deg/s in (0, 360]
    stick_limit: 1.0              # |stick| is clamped to this (the app's own Python client uses 0.3); in (0, 1]
    setpoint_timeout_s: 0.5       # older setpoints become a zero stick; s in (0, 10]
    http_timeout_s: 1.0           # one command: connect, send, reply; s in (0, 30]
    connect_timeout_s: 5.0        # probe, and waiting for telemetry with a position; s in (0, 300]
    takeoff_timeout_s: 30.0       # /send/takeoff until airborne above takeoff_done_alt_m; s in (0, 600]
    command_timeout_s: 5.0        # land / RTH / virtual stick until telemetry shows it (a reply proves nothing); s in (0, 300]
    takeoff_done_alt_m: 1.0       # the app's auto take-off is done above this height (DJI hovers about 1.2 m up); m in (0, 20]
    max_line_bytes: 1048576       # a longer telemetry line is refused and its bytes dropped; bytes in [1024, 1073741824]
    safety_token: ""              # X-Safety-Token sent with every command (newer app builds; empty: none, doac is the pilot computer)
    guardian_action: hover        # what the stick guardian does after zeroing the sticks when doac dies
    discovery_port: 30000         # UDP port of the app's discovery (wildbridge:auto); in [1, 65535]
    discovery_target: "255.255.255.255"  # where wildbridge:auto sends DISCOVER_WILDBRIDGE (a broadcast address or one host)
    discovery_timeout_s: 3.0      # wildbridge:auto waits this long for an answer; s in (0, 60]

# Closed-loop simulator (doac sim, sim-vehicle, fly --vehicle sim; docs/simulator.md).
# Scenarios overlay this section.
sim:
  duration_s: 120.0               # flight seconds per episode; s in (0, 86400]
  fps: 30.0                       # camera / controller rate; Hz in [1, 240]
  appearance_latency_s: 0.5       # the appearance check's verdicts reach the controller this long after each question (mission.appearance; fixed, so that runs repeat); s in [0, 3600]
  restart_when_done: false        # true: a finished controller (paper: first capture) starts afresh; false: it hovers
  paper_yaw_scale: 2.0            # rad/s of one unit of the paper's yaw (0.15 -> 0.3 rad/s); rad/s in [0, 100]
  paper_forward_scale: 20.0       # m/s of one unit of the paper's forward (0.10 -> 2 m/s); m/s in [0, 1000]
  seed: 1                         # world seed of doac fly --vehicle sim; in [0, 2147483647]
  population_seed: 1              # who the animals are (their coats), whatever the episode seed: missions with one population seed meet the same individuals; in [0, 2147483647]
  herd: [{species: zebra, count: 12}]  # the animals: a list of {species, count}
  herd_spread_m: 15.0             # animals within this radius of the centre; m in [0, 10000]
  herd_distance_m: 0.0            # herd centre north of home; m in [-100000, 100000]
  bushes: 0                       # bushes (occlusion); in [0, 10000]
  bush_spread_m: 25.0             # bushes within this radius; m in [0, 100000]

  # Where home is (GPS in EXIF and telemetry).
  origin:
    lat_deg: 0.29                 # latitude (near Mpala, Kenya); deg in [-85, 85]
    lon_deg: 36.9                 # longitude; deg in [-180, 180]
    alt_m: 1800.0                 # altitude above sea level; m in [-500, 9000]

  # The simulated airframe.
  drone:
    start_distance_m: 30.0        # start south of the herd centre, nose toward it; m in [0, 10000]
    start_alt_m: 15.0             # start height above ground; m in [0, 10000]
    tau_s: 0.4                    # first-order velocity response; s in (0, 100]
    max_accel_mps2: 4.0           # acceleration limit; m/s^2 in (0, 100]
    max_speed_mps: 12.0           # airframe limit, before safety; m/s in (0, 100]
    max_vertical_mps: 3.0         # airframe vertical limit; m/s in (0, 50]
    max_yaw_rate_rps: 1.75        # airframe yaw-rate limit; rad/s in (0, 20]
    endurance_s: 1500.0           # hover endurance on a full battery; s in (0, 1000000]
    drag_power: 0.01              # extra drain per (m/s)^2, relative to hover; 1/(m/s)^2 in [0, 10]
    gust_sigma_mps: 0.3           # wind gusts not rejected by the autopilot; m/s in [0, 50]
    gust_tau_s: 2.0               # gust correlation time; s in (0, 1000]

  # Herd behaviour (rates per second).
  behaviour:
    heading_noise_rps: 0.15       # random walk of heading while grazing; rad/s in [0, 10]
    turn_rate_per_s: 0.05         # larger re-orientations while grazing; 1/s in [0, 100]
    walk_rate_per_s: 0.01         # the herd starts walking; 1/s in [0, 100]
    walk_speed_mps: 1.0           # walking speed; m/s in [0, 50]
    walk_duration_s: 20.0         # how long a walk lasts; s in [0, 86400]
    vigilance_rate_per_s: 0.02    # spontaneous head-up; 1/s in [0, 100]
    vigilance_duration_s: 6.0     # how long vigilance lasts; s in [0, 86400]
    flee_duration_s: 8.0          # how long a flight lasts; s in [0, 86400]
    contagion: 0.5                # chance a herd mate within 15 m joins a flight; in [0, 1]
    altitude_weight: 1.5          # altitude counts this much in the threat distance; in [0, 100]
    flee_scale: 1.0               # multiplies every species' flee rate (skittish > 1); in [0, 1000]
    fid_scale: 1.0                # multiplies every flight-initiation distance; in [0, 1000]

  # What the simulated detector and pose classifier report.
  perception:
    detector_input_px: 640.0      # boxes are scaled by this / frame width; px in (0, 65536]
    det_half_px: 20.0             # min side (detector px) detected with half of det_p_max; px in [0, 10000]
    det_slope_px: 4.0             # width of that step; px in (0, 10000]
    det_p_max: 0.97               # detection probability of big boxes; in [0, 1]
    jitter_frac: 0.03             # box edge noise, share of the box side; in [0, 1]
    fp_rate: 0.02                 # false positives per frame; 1/frame in [0, 1000]
    pose_accuracy: 0.75           # pose accuracy on good views; in [0, 1]
    pose_neighbour: 0.18          # errors to a neighbouring pose (both together); in [0, 1]
    steep_start_deg: 35.0         # lateral views blur from here...; deg in [0, 90]
    steep_full_deg: 75.0          # ...to fully ambiguous here (>= steep_start_deg); deg in [0, 90]
    pose_resample_p: 0.35         # per frame: chance of a fresh classifier error; in [0, 1]
    latency_frames: 3             # frames between exposure and controller; frames in [0, 1000]

  # Ground truth: what counts as a usable re-identification picture.
  usable:
    flank_tolerance_deg: 22.5     # relative azimuth within this of +-90; deg in [0, 180]
    min_box_w_px: 500.0           # true (unjittered) box width; px in [0, 65536]
    min_box_h_px: 500.0           # true box height; px in [0, 65536]
    min_visible_frac: 0.9         # share not occluded; in [0, 1]
    max_depression_deg: 45.0      # camera depression at most; deg in [0, 90]
    allow_truncated: false        # a box cut by the frame edge counts

  # Flight behaviour per species, overriding the built-ins (zebra, giraffe, onager,
  # wild_dog, gazelle).
  # species: {<name>: {flight_initiation_m, flee_rate_per_s, flee_speed_mps, graze_speed_mps}}
