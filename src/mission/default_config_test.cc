// config/default.yaml documents the built-in defaults: it must parse, build
// every profile, and say exactly what the code does without it.
#include <gtest/gtest.h>

#include "mission/baselines.h"
#include "mission/disturbance_guard.h"
#include "mission/mission_config.h"
#include "mission/orbit_config.h"
#include "mission/pose_fusion.h"
#include "mission/species.h"
#include "tracking/byte_tracker.h"

namespace doac {
namespace {

Json DefaultYaml() { return LoadConfigFile(std::string(DOAC_SOURCE_DIR) + "/config/default.yaml"); }

TEST(DefaultConfigTest, BuildsEveryProfile) {
  const Json cfg = DefaultYaml();
  for (const char* p : {"paper", "orbit", "hover", "track"}) {
    EXPECT_EQ(MakeController(p, cfg)->Name(), p);
  }
  EXPECT_EQ(GetString(cfg["mission"], "ego_motion", "", "mission"), "commands");
}

TEST(DefaultConfigTest, FileMatchesBuiltInDefaults) {
  const Json y = DefaultYaml();
  const Json e = Json::object();
  const PaperConfig a = PaperConfigFromConfig(y), b = PaperConfigFromConfig(e);
  EXPECT_EQ(a.lock_iou, b.lock_iou);
  EXPECT_EQ(a.vote_window, b.vote_window);
  EXPECT_EQ(a.side_window, b.side_window);
  EXPECT_EQ(a.side_needed, b.side_needed);
  EXPECT_EQ(a.yaw_step, b.yaw_step);
  EXPECT_EQ(a.forward_step, b.forward_step);
  EXPECT_EQ(a.ratio, b.ratio);
  EXPECT_EQ(a.abs_px, b.abs_px);
  EXPECT_EQ(a.timeout_steps, b.timeout_steps);
  EXPECT_EQ(a.yaw_scale, b.yaw_scale);
  EXPECT_EQ(a.forward_scale, b.forward_scale);

  const OrbitConfig o = OrbitConfigFromConfig(y), p = OrbitConfigFromConfig(e);
  EXPECT_EQ(o.standoff_m, p.standoff_m);
  EXPECT_EQ(o.orbit_radius_m, p.orbit_radius_m);
  EXPECT_EQ(o.orbit_speed_mps, p.orbit_speed_mps);
  EXPECT_EQ(o.max_forward_mps, p.max_forward_mps);
  EXPECT_EQ(o.min_approach_mps, p.min_approach_mps);
  EXPECT_EQ(o.max_backoff_mps, p.max_backoff_mps);
  EXPECT_EQ(o.max_lateral_mps, p.max_lateral_mps);
  EXPECT_EQ(o.max_speed_mps, p.max_speed_mps);
  EXPECT_EQ(o.max_yaw_rate_rps, p.max_yaw_rate_rps);
  EXPECT_EQ(o.yaw_gain, p.yaw_gain);
  EXPECT_EQ(o.range_gain, p.range_gain);
  EXPECT_EQ(o.standoff_gain, p.standoff_gain);
  EXPECT_EQ(o.slow_zone, p.slow_zone);
  EXPECT_EQ(o.target_timeout_s, p.target_timeout_s);
  EXPECT_EQ(o.approach_alt_m, p.approach_alt_m);
  EXPECT_EQ(o.max_vertical_mps, p.max_vertical_mps);
  EXPECT_EQ(o.vertical_gain, p.vertical_gain);
  EXPECT_EQ(o.lost_timeout_s, p.lost_timeout_s);
  EXPECT_EQ(o.search_yaw_rate_rps, p.search_yaw_rate_rps);
  EXPECT_EQ(o.search_climb_mps, p.search_climb_mps);
  EXPECT_EQ(o.search_max_alt_m, p.search_max_alt_m);
  EXPECT_EQ(o.capture_on_timeout, p.capture_on_timeout);
  EXPECT_EQ(o.max_captures, p.max_captures);
  EXPECT_EQ(o.tilt_margin, p.tilt_margin);
  EXPECT_EQ(o.motion_min_bl_s, p.motion_min_bl_s);
  EXPECT_EQ(o.default_direction, p.default_direction);

  const TrackerConfig t = TrackerConfigFromConfig(y), u = TrackerConfigFromConfig(e);
  EXPECT_EQ(t.high_conf, u.high_conf);
  EXPECT_EQ(t.low_conf, u.low_conf);
  EXPECT_EQ(t.new_track_conf, u.new_track_conf);
  EXPECT_EQ(t.match_iou, u.match_iou);
  EXPECT_EQ(t.low_match_iou, u.low_match_iou);
  EXPECT_EQ(t.tentative_iou, u.tentative_iou);
  EXPECT_EQ(t.min_hits, u.min_hits);
  EXPECT_EQ(t.max_age, u.max_age);
  EXPECT_NEAR(t.default_dt, u.default_dt, 1e-6);

  const PoseFusionConfig f = PoseFusionConfigFromConfig(y), g = PoseFusionConfigFromConfig(e);
  EXPECT_EQ(f.decay_s, g.decay_s);
  EXPECT_EQ(f.gate, g.gate);
  EXPECT_EQ(f.release, g.release);
  EXPECT_EQ(f.min_obs, g.min_obs);
  EXPECT_EQ(f.raw_must_agree, g.raw_must_agree);

  const GuardConfig k = GuardConfigFromConfig(y), l = GuardConfigFromConfig(e);
  EXPECT_EQ(k.enabled, l.enabled);
  EXPECT_EQ(k.flee_bl_s, l.flee_bl_s);
  EXPECT_EQ(k.group_fraction, l.group_fraction);
  EXPECT_EQ(k.min_group, l.min_group);
  EXPECT_EQ(k.min_track_hits, l.min_track_hits);
  EXPECT_EQ(k.calm_s, l.calm_s);
  EXPECT_EQ(k.action, l.action);
  EXPECT_EQ(k.backoff_mps, l.backoff_mps);
  EXPECT_EQ(k.backoff_s, l.backoff_s);

  const TrackBaselineConfig m = TrackBaselineFromConfig(y), q = TrackBaselineFromConfig(e);
  EXPECT_EQ(m.target_side_px, q.target_side_px);
  EXPECT_EQ(m.tolerance, q.tolerance);
  EXPECT_EQ(m.centre_band, q.centre_band);
  EXPECT_EQ(m.speed_mps, q.speed_mps);
  EXPECT_EQ(m.yaw_gain, q.yaw_gain);

  const CaptureCriteria c = CaptureCriteriaFromConfig(y), d = CaptureCriteriaFromConfig(e);
  EXPECT_EQ(c.min_w_px, d.min_w_px);
  EXPECT_EQ(c.min_h_px, d.min_h_px);
  EXPECT_EQ(c.min_frame_ratio, d.min_frame_ratio);
  EXPECT_EQ(DetectionFilterFromConfig(y).conf_threshold,
            DetectionFilterFromConfig(e).conf_threshold);

  const CameraConfig cy = CameraFromConfig(y), ce = CameraFromConfig(e);
  EXPECT_EQ(cy.width, ce.width);
  EXPECT_EQ(cy.height, ce.height);
  EXPECT_EQ(cy.hfov_deg, ce.hfov_deg);

  const SpeciesTable sy = SpeciesTable::FromConfig(y), se = SpeciesTable::FromConfig(e);
  EXPECT_EQ(sy.Names(), se.Names());
  for (const std::string& n : se.Names()) {
    EXPECT_EQ(sy.Get(n, "t").body_length_m, se.Get(n, "t").body_length_m) << n;
    EXPECT_EQ(sy.Get(n, "t").body_height_m, se.Get(n, "t").body_height_m) << n;
    EXPECT_EQ(sy.Get(n, "t").surfaces, se.Get(n, "t").surfaces) << n;
    EXPECT_EQ(sy.Get(n, "t").class_names, se.Get(n, "t").class_names) << n;
  }
}

}  // namespace
}  // namespace doac
