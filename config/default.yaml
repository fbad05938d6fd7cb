# doac default configuration. Every key is optional: a missing key takes the
# default written here (the same defaults are built into the code), so copy
# only what you change. Override single keys on the command line with
#   --set mission.orbit.standoff_m=9
# Reference: docs/config.md.

camera:
  width: 3840        # native image width, px (frames of another width are scaled)
  height: 2160       # native image height, px
  hfov_deg: 69       # horizontal field of view, degrees (focal px = width/2 / tan(hfov/2))

mission:
  species: zebra     # a name from `species:` below, or "auto" (from the detector class name)
  fallback_species: zebra  # used by "auto" when a class name matches no species
  conf_threshold: 0.25     # detections below this confidence are ignored
  classes: []        # keep only these detector classes (ids or names); empty = all
  # class_names: []  # the detector's names by id; front ends fill this from the model
  ego_motion: commands     # what moved the camera (orbit/hover/track tracking):
                           # commands | telemetry | none (recorded video: use none)

  # What a usable re-identification picture is (orbit, hover, track).
  capture:
    min_box_w_px: 500       # box at least this wide...
    min_box_h_px: 500       # ...and this high (after clipping to the frame)
    min_frame_ratio: 0      # or min(w,h) >= ratio * min(frame w,h); 0 = off
    size_margin: 0.1        # a box must beat the size by 10 % (detector boxes jitter)

  # Profile "paper": the published evaluation, number for number. Change
  # these only to explore; the defaults reproduce the paper.
  paper:
    lock_iou: 0.3           # keep last frame's target when IoU >= this, else the largest box
    vote_window: 5          # majority vote over the last N raw poses
    side_window: 7          # window of "raw pose is left/right" flags...
    side_needed: 5          # ...that must hold this many before approaching
    yaw_step: 0.15          # unitless yaw of one orient/scan step
    forward_step: 0.10      # unitless forward command while approaching
    ratio: 0.1              # ratio_threshold: min(w,h) >= ratio * min(frame w,h)
    abs_px: 500             # abs_500x500: w >= abs_px and h >= abs_px
    timeout_steps: 300      # timeout_best_effort after this many approach steps
    yaw_scale: 1.0          # multiplies yaw (the simulator maps it to rad/s)
    forward_scale: 1.0      # multiplies forward (the simulator maps it to m/s)

  # Multi-object tracker (orbit, hover, track): ByteTrack-style.
  tracker:
    high_conf: 0.5          # first association stage
    low_conf: 0.1           # second stage for weak detections (>= conf_threshold anyway)
    new_track_conf: 0.6     # an unmatched detection this confident starts a track
    match_iou: 0.2          # min IoU to a predicted box, first stage
    low_match_iou: 0.5      # min IoU, second stage
    tentative_iou: 0.3      # min IoU for tracks not yet confirmed
    min_hits: 2             # detections before a track is confirmed
    max_age: 30             # frames a lost track coasts before it is dropped
    default_dt: 0.033333    # seconds between frames when timestamps do not advance

  # Pose fused over each track.
  pose:
    decay_s: 1.0            # a view's weight falls by e every decay_s seconds
    gate: 0.6               # fused probability of a wanted pose needed to approach
    release: 0.4            # while approaching, orient again only below this
    min_obs: 3              # classified frames before the fused pose counts
    raw_must_agree: true    # a capture also needs the frame's own pose to be wanted

  # Profile "orbit" (SI units, body frame).
  orbit:
    standoff_m: 12.0        # never closer to the target (estimated camera-to-animal distance)
    orbit_radius_m: 20.0    # circle the target at this distance while orienting
    orbit_speed_mps: 1.5    # sideways speed while circling
    max_forward_mps: 2.0    # approach speed far from the goal size
    min_approach_mps: 0.3   # approach speed just short of it
    max_backoff_mps: 1.0    # reverse speed (inside the standoff)
    max_lateral_mps: 2.0
    max_speed_mps: 3.0      # horizontal speed, all components together
    max_yaw_rate_rps: 0.5
    yaw_gain: 1.5           # rad/s of yaw per rad of bearing error
    range_gain: 0.3         # m/s per m of distance error while circling
    standoff_gain: 0.5      # m/s per m left before the standoff (braking)
    slow_zone: 0.5          # approach slows over the last 50 % of the size gap
    approach_alt_m: 14.0    # with telemetry: descend toward this height while approaching; 0 = off
    max_vertical_mps: 1.0
    vertical_gain: 0.5      # m/s of descent per m above approach_alt_m
    target_timeout_s: 120   # give up on one animal after this long
    capture_on_timeout: true  # at the timeout keep a best-effort picture if the flank is seen
    lost_timeout_s: 3.0     # a target out of sight this long is given up
    max_captures: 0         # stop after this many captures; 0 = every animal
    search_yaw_rate_rps: 0.2  # turn slowly when nothing is tracked
    search_climb_mps: 0.0   # climb while searching (0 = hold altitude)
    search_max_alt_m: 40.0  # ...up to this height above ground (needs telemetry)
    tilt_margin: 0.05       # front/back: neighbour-pose probability margin that picks the side
    motion_min_bl_s: 0.2    # front/back: else orbit the way the animal walks, if this fast
    default_direction: 1    # front/back with no clue: +1 orbit right first, -1 left
    # Framing: a box cut by the frame edge is never captured.
    edge_margin_frac: 0.03  # a capture needs the box this share of the shorter frame side clear of every edge
    frame_fill_max: 0.85    # back off when the box fills more of the frame's width or height
    orbit_fill: 0.6         # circle no closer than where the animal fills this share of the frame
    # Capture goals per individual (species.<name>.flanks): a burst of frames per flank.
    flank_frames: 5         # candidate frames per flank (exports keep the best export.frames_per_flank)
    flank_frame_interval_s: 0.4  # between two frames of one burst
    flank_burst_s: 4.0      # a burst ends this long after its first frame

  # Where the animal stood (ground position from the box, camera and telemetry):
  # one-sigma errors behind the uncertainty radius.
  position:
    gps_sigma_m: 2.0        # the drone's horizontal position
    altitude_sigma_m: 1.0   # height above the animal's ground
    pitch_sigma_deg: 1.0    # gimbal pitch
    heading_sigma_deg: 3.0  # compass heading
    box_bottom_sigma_frac: 0.03  # box bottom, as a share of the box height
    min_depression_deg: 3   # flatter rays give no position

  # Disturbance guard (orbit).
  guard:
    enabled: true
    flee_bl_s: 1.0          # own speed, body lengths per second, that counts as fleeing
    group_fraction: 0.5     # ...for this share of the group
    min_group: 2            # the group rule needs at least this many animals
    min_track_hits: 5       # young tracks are ignored (velocity not settled)
    calm_s: 10.0            # quiet this long before approaching again
    action: hold            # hold | back_off
    backoff_mps: 1.0        # back_off: reverse at this speed...
    backoff_s: 3.0          # ...for this long, then hold

  # Baseline "track" (herd tracking).
  track:
    target_side_px: 500     # mean longest box side to hold
    tolerance: 0.25         # +-25 % band without forward motion
    centre_band: 0.5        # keep the herd centroid in the centre 50 % of the width
    speed_mps: 1.0
    yaw_gain: 1.0

# Species: size (for distance from box size) and the views that show the
# surface of interest. Add a species by adding a section; unknown keys of a
# built-in keep their defaults.
species:
  zebra:
    body_length_m: 2.5
    body_height_m: 1.4
    surfaces: [left, right]       # flank stripes
    class_names: [zebra]          # detector class names containing this mean zebra
    flanks: [left, right]         # capture goals per individual (one side allowed: [right])
  giraffe:
    body_length_m: 3.5
    body_height_m: 5.0
    surfaces: [left, right]       # coat patches on flank and neck
    class_names: [giraffe]
    flanks: [left, right]
  tiger:
    body_length_m: 2.5
    body_height_m: 1.0
    surfaces: [left, right]       # flank stripes
    class_names: [tiger]
    flanks: [left, right]
  elephant:
    body_length_m: 6.0
    body_height_m: 3.0
    surfaces: [front, front-left, left, right, front-right]  # ear outlines
    class_names: [elephant]
    flanks: []                    # one picture of any surface
  wild_dog:
    body_length_m: 1.1
    body_height_m: 0.7
    surfaces: [left, right]       # coat patches
    class_names: [wild_dog, wild dog, painted]
    flanks: [left, right]

# Quality score of a capture (docs/export.md): ranks the frames of one
# individual and flank. score = size * sharpness * pose * edge * overlap.
capture_quality:
  full_size_px: 500         # a box this big (shorter side) scores 1 on size
  sharpness_half: 100       # Laplacian variance (crop scaled to 256 px) scoring 0.5
  edge_penalty: 0.5         # factor for a box touching the frame edge
  edge_margin_px: 2         # "touching": within this of the edge

# `doac export` (docs/export.md). Flags --location-id, --species, --best win.
export:
  location_id: ""           # Encounter.locationID
  frames_per_flank: 3       # best K frames per individual and flank, by quality score
  bbox_source: doac         # Encounter.mediaAssetN.bboxSource when a record names no detector
  species_override: ""      # an entry of export.species for every capture; "" = by detector class
  # Detector class name (lower case, '_' for ' ' and '-') -> Wildbook's names.
  species:
    zebra:               {genus: Equus, specific_epithet: quagga, animal_type: zebra_plains}
    plains_zebra:        {genus: Equus, specific_epithet: quagga, animal_type: zebra_plains}
    grevys_zebra:        {genus: Equus, specific_epithet: grevyi, animal_type: zebra_grevys}
    giraffe:             {genus: Giraffa, specific_epithet: reticulata, animal_type: giraffe_reticulated}
    reticulated_giraffe: {genus: Giraffa, specific_epithet: reticulata, animal_type: giraffe_reticulated}
    masai_giraffe:       {genus: Giraffa, specific_epithet: tippelskirchi, animal_type: giraffe_masai}
    wild_dog:            {genus: Lycaon, specific_epithet: pictus, animal_type: wild_dog}
    onager:              {genus: Equus, specific_epithet: hemionus, animal_type: onager}

# Flight limits, enforced on every command to every vehicle (docs/flight.md).
safety:
  max_speed_mps: 3.0         # horizontal speed
  max_vertical_mps: 1.0
  max_yaw_rate_rps: 0.6      # rad/s
  min_alt_m: 8.0             # altitude band above take-off: no descending at the floor...
  max_alt_m: 60.0            # ...no climbing at the ceiling
  geofence_radius_m: 300.0   # around home; at the edge only inward motion
  min_standoff_m: 10.0       # no velocity toward an animal closer than this
  perception_timeout_s: 0.5  # no fresh perception this long: hover
  heartbeat_timeout_s: 1.5   # no vehicle heartbeat this long: hover, mission paused
  battery_reserve_frac: 0.2  # below this...
  battery_action: return     # ...return | land | hover

# The MAVLink link to a PX4 / ArduPilot vehicle (docs/flight.md).
vehicle:
  sysid: 255                 # doac's system id (a ground station)
  compid: 190
  setpoint_hz: 20            # setpoint stream rate, 10..100
  setpoint_timeout_s: 0.5    # a command not refreshed this long becomes zero velocity
  command_timeout_s: 1.5     # wait for COMMAND_ACK (three attempts)
  takeoff_climb_mps: 1.0     # PX4: offboard climb speed for --takeoff
  frame: body_offset_ned     # or body_ned
  gimbal_pitch_deg: -90      # camera mount angle (0 horizon, -90 nadir); set it to yours

# Closed-loop simulator (doac sim; docs/simulator.md). Scenarios overlay this.
sim:
  duration_s: 120          # flight seconds per episode
  fps: 30                  # camera / controller rate
  restart_when_done: false # true: a finished controller (paper: first capture) starts afresh; false: it hovers
  paper_yaw_scale: 2.0     # paper's unitless yaw 0.15 -> 0.3 rad/s
  paper_forward_scale: 20.0  # paper's forward 0.10 -> 2 m/s
  origin: {lat_deg: 0.29, lon_deg: 36.90, alt_m: 1800}  # near Mpala, Kenya
  drone: {start_distance_m: 30, start_alt_m: 15, gimbal_pitch_deg: -30, tau_s: 0.4,
          max_accel_mps2: 4, gust_sigma_mps: 0.3, endurance_s: 1500}
  perception: {det_half_px: 20, pose_accuracy: 0.75, pose_neighbour: 0.18, fp_rate: 0.02,
               latency_frames: 3}
  usable: {flank_tolerance_deg: 22.5, min_box_w_px: 500, min_box_h_px: 500,
           min_visible_frac: 0.9, max_depression_deg: 45}
