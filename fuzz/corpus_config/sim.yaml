sim:
  duration_s: 120.0
  fps: 30.0
  restart_when_done: false
  paper_yaw_scale: 2.0
  paper_forward_scale: 20.0
  seed: 1
  herd:
  - species: zebra
    count: 12
  herd_spread_m: 15.0
  herd_distance_m: 0.0
  bushes: 0
  bush_spread_m: 25.0
  origin:
    lat_deg: 0.29
    lon_deg: 36.9
    alt_m: 1800.0
  drone:
    start_distance_m: 30.0
    start_alt_m: 15.0
    tau_s: 0.4
    max_accel_mps2: 4.0
    max_speed_mps: 12.0
    max_vertical_mps: 3.0
    max_yaw_rate_rps: 1.75
    endurance_s: 1500.0
    drag_power: 0.01
    gust_sigma_mps: 0.3
    gust_tau_s: 2.0
  behaviour:
    heading_noise_rps: 0.15
    turn_rate_per_s: 0.05
    walk_rate_per_s: 0.01
    walk_speed_mps: 1.0
    walk_duration_s: 20.0
    vigilance_rate_per_s: 0.02
    vigilance_duration_s: 6.0
    flee_duration_s: 8.0
    contagion: 0.5
    altitude_weight: 1.5
    flee_scale: 1.0
    fid_scale: 1.0
  perception:
    detector_input_px: 640.0
    det_half_px: 20.0
    det_slope_px: 4.0
    det_p_max: 0.97
    jitter_frac: 0.03
    fp_rate: 0.02
    pose_accuracy: 0.75
    pose_neighbour: 0.18
    steep_start_deg: 35.0
    steep_full_deg: 75.0
    pose_resample_p: 0.35
    latency_frames: 3
  usable:
    flank_tolerance_deg: 22.5
    min_box_w_px: 500.0
    min_box_h_px: 500.0
    min_visible_frac: 0.9
    max_depression_deg: 45.0
    allow_truncated: false
