vehicle:
  sysid: 255
  compid: 190
  setpoint_hz: 20.0
  setpoint_timeout_s: 0.5
  command_timeout_s: 1.5
  takeoff_climb_mps: 1.0
  frame: body_offset_ned
  anafi:
    controller_name: doac
    d2c_port: 0
    pcmd_hz: 20.0
    setpoint_timeout_s: 0.5
    connect_timeout_s: 5.0
    takeoff_timeout_s: 30.0
    command_timeout_s: 3.0
    drag_per_s: 0.45
    max_tilt_deg: 0.0
    max_vertical_speed_mps: 0.0
    max_rotation_speed_dps: 0.0
    ack_timeout_s: 0.15
    max_retries: 5
