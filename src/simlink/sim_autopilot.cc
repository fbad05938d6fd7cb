#include "simlink/sim_autopilot.h"

#include <chrono>
#include <cmath>
#include <thread>

#include "core/error.h"
#include "simlink/paced_run.h"
#include "vehicle/autopilot_modes.h"

namespace doac {
namespace mv = mavlink;
namespace {}  // namespace

std::string CheckFlavour(const std::string& f) {
  if (f != "px4" && f != "ardupilot") {
    throw Error("--autopilot " + f + ": expected px4 or ardupilot");
  }
  return f;
}

SimAutopilot::SimAutopilot(sim::World* world, const std::string& url, const SimAutopilotConfig& cfg)
    : world_(world),
      cfg_(cfg),
      link_(url, static_cast<uint8_t>(cfg.sysid), static_cast<uint8_t>(cfg.compid)) {
  CheckFlavour(cfg_.flavour);
  if (cfg_.telemetry_hz < 10 || cfg_.telemetry_hz > 50) {
    throw Error("telemetry_hz: must be 10..50, got " + std::to_string(cfg_.telemetry_hz));
  }
  if (cfg_.start_on_ground) {
    sim::DroneState& d = world_->mutable_drone();
    d.pos.z() = -0.5;  // the world's ground level for the airframe
    d.vel.setZero();
    armed_ = false;
  }
  next_tel_ = next_hb_ = next_sys_ = world_->t();
  now_ = world_->t();
}

std::string SimAutopilot::mode() const {
  return ModeName(px4() ? mv::kMavAutopilotPx4 : mv::kMavAutopilotArdupilot, CustomMode());
}

uint32_t SimAutopilot::CustomMode() const {
  if (px4()) {
    switch (mode_) {
      case Mode::kControl:
        return Px4CustomMode(kPx4MainOffboard);
      case Mode::kTakeoff:
        return Px4CustomMode(kPx4MainAuto, kPx4SubAutoTakeoff);
      case Mode::kLand:
        return Px4CustomMode(kPx4MainAuto, kPx4SubAutoLand);
      case Mode::kRtl:
        return Px4CustomMode(kPx4MainAuto, kPx4SubAutoRtl);
      case Mode::kHold:
        return Px4CustomMode(kPx4MainAuto, kPx4SubAutoLoiter);
    }
  }
  switch (mode_) {
    case Mode::kControl:
    case Mode::kTakeoff:
      return kCopterGuided;  // GUIDED takeoff stays GUIDED
    case Mode::kLand:
      return kCopterLand;
    case Mode::kRtl:
      return kCopterRtl;
    case Mode::kHold:
      return kCopterLoiter;
  }
  return 0;
}

void SimAutopilot::Service(int timeout_ms) {
  for (const auto& r : link_.Poll(timeout_ms)) Handle(r);
}

void SimAutopilot::Ack(uint16_t command, uint8_t result) {
  if (!transmitting_) return;
  mv::CommandAck a;
  a.command = command;
  a.result = result;
  link_.Send(a);
}

void SimAutopilot::Handle(const mv::Received& r) {
  if (auto* sp = std::get_if<mv::SetPositionTargetLocalNed>(&r.msg)) {
    if (sp->target_system != cfg_.sysid && sp->target_system != 0) return;
    if ((sp->type_mask & (8 | 16 | 32)) != 0) return;  // only velocity setpoints
    const bool yaw_rate = !(sp->type_mask & 2048);
    Command c;
    if (sp->coordinate_frame == mv::kFrameLocalNed) {
      // World-frame velocity: rotate into the body frame.
      const double y = world_->drone().yaw, cs = std::cos(y), sn = std::sin(y);
      c.forward = static_cast<float>(sp->vx * cs + sp->vy * sn);
      c.lateral = static_cast<float>(-sp->vx * sn + sp->vy * cs);
    } else if (sp->coordinate_frame == mv::kFrameBodyNed ||
               sp->coordinate_frame == mv::kFrameBodyOffsetNed) {
      c.forward = sp->vx;
      c.lateral = sp->vy;
    } else {
      return;  // unsupported frame: ignored, as autopilots do
    }
    c.vertical = sp->vz;
    c.yaw_rate = yaw_rate ? sp->yaw_rate : 0.f;
    if (!std::isfinite(c.forward) || !std::isfinite(c.lateral) || !std::isfinite(c.vertical) ||
        !std::isfinite(c.yaw_rate)) {
      return;
    }
    setpoint_ = c;
    setpoint_t_ = world_->t();
    ++setpoints_;
  } else if (auto* c = std::get_if<mv::CommandLong>(&r.msg)) {
    if (c->target_system == cfg_.sysid || c->target_system == 0) HandleCommand(*c);
  }
}

void SimAutopilot::HandleCommand(const mv::CommandLong& c) {
  const double alt = world_->drone().altitude();
  switch (c.command) {
    case mv::kCmdDoSetMode: {
      const uint32_t m = static_cast<uint32_t>(c.param[1]);
      const bool fresh = world_->t() - setpoint_t_ <= cfg_.setpoint_timeout_s;
      if (px4()) {
        const uint32_t sub = static_cast<uint32_t>(c.param[2]);
        if (m == kPx4MainOffboard) {
          if (!fresh) return Ack(c.command, mv::kResultTemporarilyRejected);
          mode_ = Mode::kControl;
        } else if (m == kPx4MainAuto && sub == kPx4SubAutoLand) {
          mode_ = Mode::kLand;
        } else if (m == kPx4MainAuto && sub == kPx4SubAutoRtl) {
          mode_ = Mode::kRtl;
        } else if (m == kPx4MainAuto || m == kPx4MainPosctl) {
          mode_ = Mode::kHold;
        } else {
          return Ack(c.command, mv::kResultUnsupported);
        }
      } else {
        if (m == kCopterGuided) {
          mode_ = Mode::kControl;
        } else if (m == kCopterLand) {
          mode_ = Mode::kLand;
        } else if (m == kCopterRtl) {
          mode_ = Mode::kRtl;
        } else if (m == kCopterLoiter) {
          mode_ = Mode::kHold;
        } else {
          return Ack(c.command, mv::kResultUnsupported);
        }
      }
      return Ack(c.command, mv::kResultAccepted);
    }
    case mv::kCmdComponentArmDisarm:
      if (c.param[0] >= 0.5f) {
        armed_ = true;
      } else {
        // Disarming in the air only when forced (magic 21196, as PX4).
        if (alt > kSimGroundAltM && static_cast<int>(c.param[1]) != 21196) {
          return Ack(c.command, mv::kResultDenied);
        }
        armed_ = false;
      }
      return Ack(c.command, mv::kResultAccepted);
    case mv::kCmdNavTakeoff: {
      if (!armed_) return Ack(c.command, mv::kResultDenied);
      if (!px4() && mode_ != Mode::kControl) return Ack(c.command, mv::kResultDenied);
      // Non-finite, non-positive or above-ceiling altitudes are refused.
      if (!std::isfinite(c.param[6]) || !(c.param[6] > 0) || c.param[6] > cfg_.ceiling_m) {
        return Ack(c.command, mv::kResultDenied);
      }
      takeoff_alt_ = c.param[6];
      mode_ = Mode::kTakeoff;
      return Ack(c.command, mv::kResultAccepted);
    }
    case mv::kCmdNavLand:
      mode_ = Mode::kLand;
      return Ack(c.command, mv::kResultAccepted);
    case mv::kCmdNavReturnToLaunch:
      mode_ = Mode::kRtl;
      return Ack(c.command, mv::kResultAccepted);
    case mv::kCmdImageStartCapture:
    case mv::kCmdDoDigicamControl: {
      ++triggers_;
      Ack(c.command, mv::kResultAccepted);
      if (!transmitting_) return;
      const Telemetry t = world_->GetTelemetry();
      mv::CameraImageCaptured ci;
      ci.time_boot_ms = static_cast<uint32_t>(world_->t() * 1000);
      ci.lat = static_cast<int32_t>(std::lround(t.lat_deg * 1e7));
      ci.lon = static_cast<int32_t>(std::lround(t.lon_deg * 1e7));
      ci.alt = static_cast<int32_t>(std::lround(t.alt_abs_m * 1e3));
      ci.relative_alt = static_cast<int32_t>(std::lround(t.alt_rel_m * 1e3));
      ci.image_index = triggers_;
      ci.camera_id = 1;
      ci.capture_result = 1;
      link_.Send(ci);
      return;
    }
    default:
      return Ack(c.command, mv::kResultUnsupported);
  }
}

void SimAutopilot::InjectFault(std::function<void(sim::World*)> f) {
  std::lock_guard<std::mutex> lock(fault_mu_);
  faults_.push_back(std::move(f));
}

void SimAutopilot::Step(double dt) {
  {
    std::vector<std::function<void(sim::World*)>> faults;
    {
      std::lock_guard<std::mutex> lock(fault_mu_);
      faults.swap(faults_);
    }
    for (auto& f : faults) f(world_);
  }
  if (pilot_takeover_.exchange(false)) mode_ = Mode::kHold;
  sim::DroneState& d = world_->mutable_drone();
  const double alt = d.altitude();
  Command cmd;
  if (armed_) {
    switch (mode_) {
      case Mode::kControl:
        if (world_->t() - setpoint_t_ <= cfg_.setpoint_timeout_s) cmd = setpoint_;
        break;
      case Mode::kTakeoff:
        if (alt < takeoff_alt_ - 0.1) {
          cmd.vertical = static_cast<float>(-cfg_.climb_mps);
        } else {
          mode_ = px4() ? Mode::kHold : Mode::kControl;
        }
        break;
      case Mode::kLand:
        cmd.vertical = static_cast<float>(cfg_.descent_mps);
        break;
      case Mode::kRtl: {
        const double n = d.pos.x(), e = d.pos.y(), r = std::hypot(n, e);
        if (r < 1.0) {
          mode_ = Mode::kLand;
          break;
        }
        const double v = std::min(cfg_.rtl_speed_mps, r);
        const double vn = -n / r * v, ve = -e / r * v, cs = std::cos(d.yaw), sn = std::sin(d.yaw);
        cmd.forward = static_cast<float>(vn * cs + ve * sn);
        cmd.lateral = static_cast<float>(-vn * sn + ve * cs);
        break;
      }
      case Mode::kHold:
        break;
    }
  }
  // Never past the ceiling: the climb slows in proportion to the room left.
  if (cmd.vertical < 0) {
    cmd.vertical =
        static_cast<float>(std::max<double>(cmd.vertical, -std::max(0.0, cfg_.ceiling_m - alt)));
  }
  applied_ = cmd;
  world_->Step(dt, cmd);
  now_ = world_->t();
  // The world keeps the airframe 0.5 m up (skids on the ground).
  if (d.altitude() <= kSimGroundAltM) {
    if (mode_ == Mode::kLand && armed_) {
      armed_ = false;  // auto-disarm on touchdown
      mode_ = Mode::kHold;
    }
  }
  SendTelemetry();
}

void SimAutopilot::SendTelemetry() {
  const double now = world_->t();
  if (!transmitting_ || !link_.has_peer()) return;
  const Telemetry t = world_->GetTelemetry();
  const uint32_t ms = static_cast<uint32_t>(now * 1000);
  if (now >= next_hb_) {
    mv::Heartbeat hb;
    hb.type = mv::kMavTypeQuadrotor;
    hb.autopilot = px4() ? mv::kMavAutopilotPx4 : mv::kMavAutopilotArdupilot;
    hb.base_mode = mv::kModeFlagCustomModeEnabled | (armed_ ? mv::kModeFlagSafetyArmed : 0) |
                   (mode_ == Mode::kControl ? mv::kModeFlagGuidedEnabled : 0);
    hb.custom_mode = CustomMode();
    hb.system_status = armed_ ? mv::kMavStateActive : mv::kMavStateStandby;
    link_.Send(hb);
    next_hb_ = now + 1.0;
  }
  if (now >= next_sys_) {
    mv::SysStatus s;
    s.voltage_battery = static_cast<uint16_t>(13200 + 3600 * t.battery_frac);
    s.battery_remaining = static_cast<int8_t>(std::lround(100 * t.battery_frac));
    link_.Send(s);
    next_sys_ = now + 0.5;
  }
  if (now >= next_tel_) {
    mv::GlobalPositionInt g;
    g.time_boot_ms = ms;
    g.lat = static_cast<int32_t>(std::lround(t.lat_deg * 1e7));
    g.lon = static_cast<int32_t>(std::lround(t.lon_deg * 1e7));
    g.alt = static_cast<int32_t>(std::lround(t.alt_abs_m * 1e3));
    g.relative_alt = static_cast<int32_t>(std::lround(t.alt_rel_m * 1e3));
    g.vx = static_cast<int16_t>(std::lround(t.vn * 100));
    g.vy = static_cast<int16_t>(std::lround(t.ve * 100));
    g.vz = static_cast<int16_t>(std::lround(t.vd * 100));
    double hdg = std::fmod(t.yaw_rad * 180.0 / M_PI, 360.0);
    if (hdg < 0) hdg += 360.0;
    g.hdg = static_cast<uint16_t>(std::lround(hdg * 100)) % 36000;
    if (position_valid_) link_.Send(g);
    mv::LocalPositionNed l;
    l.time_boot_ms = ms;
    l.x = static_cast<float>(t.north_m), l.y = static_cast<float>(t.east_m);
    l.z = static_cast<float>(t.down_m);
    l.vx = static_cast<float>(t.vn), l.vy = static_cast<float>(t.ve);
    l.vz = static_cast<float>(t.vd);
    if (position_valid_) link_.Send(l);
    mv::Attitude a;
    a.time_boot_ms = ms;
    a.yaw = static_cast<float>(sim::WrapPi(t.yaw_rad));
    a.yawspeed = applied_.yaw_rate;
    link_.Send(a);
    if (mode_ == Mode::kControl) {
      mv::PositionTargetLocalNed pt;
      pt.time_boot_ms = ms;
      pt.vx = setpoint_.forward, pt.vy = setpoint_.lateral, pt.vz = setpoint_.vertical;
      pt.yaw_rate = setpoint_.yaw_rate;
      pt.type_mask = mv::kTypeMaskVelocityYawRate;
      pt.coordinate_frame = mv::kFrameBodyOffsetNed;
      link_.Send(pt);
    }
    next_tel_ = now + 1.0 / cfg_.telemetry_hz - 1e-9;
  }
}

void SimAutopilot::Run(const std::atomic<bool>& stop, double rate_hz) {
  RunPaced(
      stop, rate_hz, [this](int wait_ms) { Service(wait_ms); }, [this](double dt) { Step(dt); });
}

}  // namespace doac
