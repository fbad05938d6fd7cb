safety:
  max_speed_mps: 3.0
  max_vertical_mps: 1.0
  max_yaw_rate_rps: 0.6
  min_alt_m: 8.0
  max_alt_m: 60.0
  geofence_radius_m: 300.0
  min_standoff_m: 10.0
  perception_timeout_s: 0.5
  heartbeat_timeout_s: 1.5
  battery_reserve_frac: 0.2
  battery_action: return
  battery_critical_frac: 0.1
