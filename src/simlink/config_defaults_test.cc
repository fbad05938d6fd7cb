// The configuration schema's defaults (core/config_schema.h, which is also
// config/default.yaml) are what the vehicle and simulator code does without
// any configuration. The mission sections are checked the same way in
// mission/default_config_test.cc.
#include <gtest/gtest.h>

#include "core/config_schema.h"
#include "sim/perception_model.h"
#include "sim/scenario.h"
#include "sim/usable.h"
#include "vehicle/mavlink_vehicle.h"
#include "vehicle/safety.h"

namespace doac {
namespace {

// The schema's defaults as doac sim sees them.
Json SimDefaults() {
  Json d = DefaultConfig();
  for (const ConfigKey& k : ConfigKeys()) {
    if (k.sim_value.is_null()) continue;
    Json* node = &d;
    size_t start = 0;
    for (size_t dot; (dot = k.path.find('.', start)) != std::string::npos; start = dot + 1) {
      node = &(*node)[k.path.substr(start, dot - start)];
    }
    (*node)[k.path.substr(start)] = k.sim_value;
  }
  return d;
}

TEST(ConfigDefaultsTest, SafetyAndVehicle) {
  const Json d = DefaultConfig(), e = Json::object();
  const SafetyConfig a = SafetyFromConfig(d), b = SafetyFromConfig(e);
  EXPECT_EQ(a.max_speed_mps, b.max_speed_mps);
  EXPECT_EQ(a.max_vertical_mps, b.max_vertical_mps);
  EXPECT_EQ(a.max_yaw_rate_rps, b.max_yaw_rate_rps);
  EXPECT_EQ(a.min_alt_m, b.min_alt_m);
  EXPECT_EQ(a.max_alt_m, b.max_alt_m);
  EXPECT_EQ(a.geofence_radius_m, b.geofence_radius_m);
  EXPECT_EQ(a.min_standoff_m, b.min_standoff_m);
  EXPECT_EQ(a.perception_timeout_s, b.perception_timeout_s);
  EXPECT_EQ(a.heartbeat_timeout_s, b.heartbeat_timeout_s);
  EXPECT_EQ(a.battery_reserve_frac, b.battery_reserve_frac);
  EXPECT_EQ(a.battery_action, b.battery_action);

  const MavlinkVehicleConfig m = MavlinkVehicleFromConfig(d), n = MavlinkVehicleFromConfig(e);
  EXPECT_EQ(m.sysid, n.sysid);
  EXPECT_EQ(m.compid, n.compid);
  EXPECT_EQ(m.setpoint_hz, n.setpoint_hz);
  EXPECT_EQ(m.setpoint_timeout_s, n.setpoint_timeout_s);
  EXPECT_EQ(m.heartbeat_timeout_s, n.heartbeat_timeout_s);
  EXPECT_EQ(m.command_timeout_s, n.command_timeout_s);
  EXPECT_EQ(m.takeoff_climb_mps, n.takeoff_climb_mps);
  EXPECT_EQ(m.frame, n.frame);
  EXPECT_EQ(m.gimbal_pitch_deg, n.gimbal_pitch_deg);
}

TEST(ConfigDefaultsTest, OneHeartbeatKeyForSafetyAndLink) {
  const Json c = ParseConfigText("safety: {heartbeat_timeout_s: 2.5}", "t");
  EXPECT_EQ(MavlinkVehicleFromConfig(c).heartbeat_timeout_s, 2.5);
  EXPECT_EQ(SafetyFromConfig(c).heartbeat_timeout_s, 2.5);
}

TEST(ConfigDefaultsTest, Simulator) {
  const Json d = SimDefaults(), e = Json::object();
  const sim::SimSettings s = sim::SimSettingsFromConfig(d), t = sim::SimSettingsFromConfig(e);
  EXPECT_EQ(s.duration_s, t.duration_s);
  EXPECT_EQ(s.fps, t.fps);
  EXPECT_EQ(s.restart_when_done, t.restart_when_done);
  EXPECT_EQ(s.paper_yaw_scale, t.paper_yaw_scale);
  EXPECT_EQ(s.paper_forward_scale, t.paper_forward_scale);

  const sim::WorldConfig w = sim::WorldConfigFromConfig(d), x = sim::WorldConfigFromConfig(e);
  EXPECT_EQ(w.origin.lat_deg, x.origin.lat_deg);
  EXPECT_EQ(w.origin.lon_deg, x.origin.lon_deg);
  EXPECT_EQ(w.origin.alt_m, x.origin.alt_m);
  EXPECT_EQ(w.herd_spread_m, x.herd_spread_m);
  EXPECT_EQ(w.herd_distance_m, x.herd_distance_m);
  EXPECT_EQ(w.bushes, x.bushes);
  EXPECT_EQ(w.bush_spread_m, x.bush_spread_m);
  EXPECT_EQ(w.herd.size(), x.herd.size());
  const sim::DroneConfig& a = w.drone;
  const sim::DroneConfig& b = x.drone;
  EXPECT_EQ(a.tau_s, b.tau_s);
  EXPECT_EQ(a.max_accel_mps2, b.max_accel_mps2);
  EXPECT_EQ(a.max_speed_mps, b.max_speed_mps);
  EXPECT_EQ(a.max_vertical_mps, b.max_vertical_mps);
  EXPECT_EQ(a.max_yaw_rate_rps, b.max_yaw_rate_rps);
  EXPECT_EQ(a.endurance_s, b.endurance_s);
  EXPECT_EQ(a.drag_power, b.drag_power);
  EXPECT_EQ(a.gust_sigma_mps, b.gust_sigma_mps);
  EXPECT_EQ(a.gust_tau_s, b.gust_tau_s);
  EXPECT_EQ(a.gimbal_pitch_deg, b.gimbal_pitch_deg);
  EXPECT_EQ(a.start_alt_m, b.start_alt_m);
  EXPECT_EQ(a.start_distance_m, b.start_distance_m);
  const sim::BehaviourConfig& f = w.behaviour;
  const sim::BehaviourConfig& g = x.behaviour;
  EXPECT_EQ(f.heading_noise_rps, g.heading_noise_rps);
  EXPECT_EQ(f.turn_rate_per_s, g.turn_rate_per_s);
  EXPECT_EQ(f.walk_rate_per_s, g.walk_rate_per_s);
  EXPECT_EQ(f.walk_speed_mps, g.walk_speed_mps);
  EXPECT_EQ(f.walk_duration_s, g.walk_duration_s);
  EXPECT_EQ(f.vigilance_rate_per_s, g.vigilance_rate_per_s);
  EXPECT_EQ(f.vigilance_duration_s, g.vigilance_duration_s);
  EXPECT_EQ(f.flee_duration_s, g.flee_duration_s);
  EXPECT_EQ(f.contagion, g.contagion);
  EXPECT_EQ(f.altitude_weight, g.altitude_weight);
  EXPECT_EQ(f.flee_scale, g.flee_scale);
  EXPECT_EQ(f.fid_scale, g.fid_scale);

  const sim::PerceptionModelConfig p = sim::PerceptionModelFromConfig(d),
                                   q = sim::PerceptionModelFromConfig(e);
  EXPECT_EQ(p.detector_input_px, q.detector_input_px);
  EXPECT_EQ(p.det_half_px, q.det_half_px);
  EXPECT_EQ(p.det_slope_px, q.det_slope_px);
  EXPECT_EQ(p.det_p_max, q.det_p_max);
  EXPECT_EQ(p.jitter_frac, q.jitter_frac);
  EXPECT_EQ(p.fp_rate, q.fp_rate);
  EXPECT_EQ(p.pose_accuracy, q.pose_accuracy);
  EXPECT_EQ(p.pose_neighbour, q.pose_neighbour);
  EXPECT_EQ(p.steep_start_deg, q.steep_start_deg);
  EXPECT_EQ(p.steep_full_deg, q.steep_full_deg);
  EXPECT_EQ(p.pose_resample_p, q.pose_resample_p);
  EXPECT_EQ(p.latency_frames, q.latency_frames);

  const sim::UsableCriteria u = sim::UsableFromConfig(d), v = sim::UsableFromConfig(e);
  EXPECT_EQ(u.flank_tolerance_deg, v.flank_tolerance_deg);
  EXPECT_EQ(u.min_box_w_px, v.min_box_w_px);
  EXPECT_EQ(u.min_box_h_px, v.min_box_h_px);
  EXPECT_EQ(u.min_visible_frac, v.min_visible_frac);
  EXPECT_EQ(u.max_depression_deg, v.max_depression_deg);
  EXPECT_EQ(u.allow_truncated, v.allow_truncated);
}

TEST(ConfigDefaultsTest, SimulatorCameraMountIsTheVehicleKey) {
  const Json c = ParseConfigText("vehicle: {gimbal_pitch_deg: -55}", "t");
  EXPECT_EQ(sim::WorldConfigFromConfig(c).drone.gimbal_pitch_deg, -55);
  EXPECT_EQ(MavlinkVehicleFromConfig(c).gimbal_pitch_deg, -55);
}

}  // namespace
}  // namespace doac
