#include "simlink/sim_anafi.h"

#include <poll.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "core/angles.h"
#include "core/error.h"
#include "simlink/paced_run.h"

namespace doac {
namespace as = arsdk;
namespace {

constexpr double kG = 9.80665;

float Clamp(float v, double lo, double hi) {
  return static_cast<float>(std::clamp<double>(v, lo, hi));
}

}  // namespace

SimAnafi::SimAnafi(sim::World* world, const SimAnafiConfig& cfg)
    : world_(world), cfg_(cfg), limits_(cfg.limits) {
  if (!(cfg_.navdata_hz > 0) || !(cfg_.position_hz > 0) || !(cfg_.pcmd_timeout_s > 0)) {
    throw Error("sim anafi: navdata_hz, position_hz and pcmd_timeout_s must be > 0");
  }
  socket_ = std::make_unique<as::UdpSocket>(cfg_.c2d_port, cfg_.bind_host);
  discovery_ =
      std::make_unique<as::DiscoveryServer>(cfg_.bind_host, cfg_.discovery_port, socket_->port());
  endpoint_ = std::make_unique<as::Endpoint>(as::Role::kDrone, cfg_.link,
                                             [this](const std::vector<uint8_t>& d) {
                                               if (transmitting_ && socket_->Send(d)) {
                                                 ++datagrams_sent_;
                                               }
                                             });
  sim::DroneState& d = world_->mutable_drone();
  if (cfg_.start_on_ground) {
    d.pos.z() = -0.5;  // the world's ground level for the airframe
    d.vel.setZero();
    state_ = as::kLanded;
  } else {
    state_ = as::kHovering;
  }
  if (cfg_.skycontroller) source_ = as::kPilotingSkyController;  // its sticks, by default
  next_nav_ = next_pos_ = world_->t();
  now_ = world_->t();
}

void SimAnafi::InjectFault(std::function<void(sim::World*)> f) {
  std::lock_guard<std::mutex> lock(fault_mu_);
  faults_.push_back(std::move(f));
}

SimAnafi::~SimAnafi() = default;

bool SimAnafi::Airborne() const {
  return state_ == as::kHovering || state_ == as::kFlying || state_ == as::kTakingOff;
}

void SimAnafi::Send(const as::Message& m) {
  if (!connected_) return;
  endpoint_->Send(m, world_->t());
}

void SimAnafi::SetState(int32_t s) {
  if (state_ == s) return;
  state_ = s;
  as::FlyingStateChanged f;
  f.state = s;
  Send(f);
}

void SimAnafi::Service(int timeout_ms) {
  pollfd p[2] = {{discovery_->fd(), POLLIN, 0}, {socket_->fd(), POLLIN, 0}};
  ::poll(p, 2, timeout_ms);
  for (const auto& h : discovery_->Poll(0)) {
    // A new controller: a new session on its d2c port.
    socket_->SetPeer(h.host, h.request.d2c_port);
    peer_host_ = h.host;
    endpoint_->Reset();
    connected_ = true;
  }
  for (const as::Datagram& d : socket_->Receive(0)) {
    if (!connected_ || d.host != peer_host_) continue;
    for (const as::Message& m : endpoint_->Receive(d.bytes.data(), d.bytes.size(), world_->t())) {
      Handle(m);
    }
  }
}

void SimAnafi::EndMove(int32_t error) {
  if (!moving_) return;
  moving_ = false;
  const sim::DroneState& d = world_->drone();
  const Eigen::Vector3d done = d.pos - move_start_;
  const double c = std::cos(move_yaw_start_), s = std::sin(move_yaw_start_);
  as::MoveByEnd e;
  e.dx = static_cast<float>(done.x() * c + done.y() * s);
  e.dy = static_cast<float>(-done.x() * s + done.y() * c);
  e.dz = static_cast<float>(done.z());
  e.dpsi = static_cast<float>(sim::WrapPi(d.yaw - move_yaw_start_));
  e.error = error;
  Send(e);
}

void SimAnafi::Handle(const as::Message& m) {
  const sim::DroneState& d = world_->drone();
  if (auto* p = std::get_if<as::Pcmd>(&m)) {
    ++pcmds_;
    pcmd_ = *p;
    pcmd_t_ = world_->t();
    const bool active = (p->flag && (p->roll || p->pitch)) || p->yaw || p->gaz;
    // The controller's sticks interrupt a move, when they fly at all.
    if (active && source_ == as::kPilotingController) EndMove(as::kMoveInterrupted);
  } else if (std::holds_alternative<as::TakeOff>(m)) {
    if (state_ == as::kLanded) SetState(as::kTakingOff);
  } else if (std::holds_alternative<as::Landing>(m)) {
    if (Airborne()) {
      EndMove(as::kMoveInterrupted);
      SetState(as::kLanding);
    }
  } else if (std::holds_alternative<as::Emergency>(m)) {
    EndMove(as::kMoveInterrupted);
    if (state_ != as::kLanded) SetState(as::kEmergency);
  } else if (auto* n = std::get_if<as::NavigateHome>(&m)) {
    as::NavigateHomeStateChanged h;
    if (n->start && Airborne() && state_ != as::kTakingOff) {
      EndMove(as::kMoveInterrupted);
      home_state_ = as::kHomeInProgress;
      h.reason = as::kReasonUserRequest;
    } else {
      if (home_state_ == as::kHomeInProgress) SetState(as::kHovering);
      home_state_ = as::kHomeAvailable;
      h.reason = as::kReasonStopped;
    }
    h.state = home_state_;
    Send(h);
  } else if (auto* mv = std::get_if<as::MoveBy>(&m)) {
    if (!Airborne() || state_ == as::kTakingOff || home_state_ == as::kHomeInProgress) {
      as::MoveByEnd e;
      e.error = as::kMoveNotAvailable;
      Send(e);
      return;
    }
    EndMove(as::kMoveInterrupted);
    const double c = std::cos(d.yaw), s = std::sin(d.yaw);
    move_start_ = d.pos;
    move_yaw_start_ = d.yaw;
    move_target_ =
        d.pos + Eigen::Vector3d(mv->dx * c - mv->dy * s, mv->dx * s + mv->dy * c, mv->dz);
    move_yaw_target_ = d.yaw + mv->dpsi;
    moving_ = std::isfinite(move_target_.sum()) && std::isfinite(move_yaw_target_);
    if (!moving_) {
      as::MoveByEnd e;
      e.error = as::kMoveUnknown;
      Send(e);
    }
  } else if (auto* t = std::get_if<as::SetMaxTilt>(&m)) {
    limits_.max_tilt_deg =
        Clamp(t->current, cfg_.min_limits.max_tilt_deg, cfg_.max_limits.max_tilt_deg);
    SendAllSettings();
  } else if (auto* v = std::get_if<as::SetMaxVerticalSpeed>(&m)) {
    limits_.max_vertical_mps =
        Clamp(v->current, cfg_.min_limits.max_vertical_mps, cfg_.max_limits.max_vertical_mps);
    SendAllSettings();
  } else if (auto* r = std::get_if<as::SetMaxRotationSpeed>(&m)) {
    limits_.max_rotation_dps =
        Clamp(r->current, cfg_.min_limits.max_rotation_dps, cfg_.max_limits.max_rotation_dps);
    SendAllSettings();
  } else if (std::holds_alternative<as::AllSettings>(m)) {
    SendAllSettings();
    Send(as::AllSettingsChanged{});
  } else if (std::holds_alternative<as::AllStates>(m)) {
    SendAllStates();
  } else if (auto* ps = std::get_if<as::SetPilotingSource>(&m)) {
    if (!cfg_.skycontroller) return;  // a drone on its own has no SkyController to ask
    source_ = ps->source == as::kPilotingController ? as::kPilotingController
                                                    : as::kPilotingSkyController;
    Send(as::PilotingSourceChanged{source_});
  } else if (auto* ph = std::get_if<as::TakePhoto>(&m)) {
    const int n = ++photos_;
    as::PhotoProgress pr;
    pr.cam_id = ph->cam_id;
    pr.result = as::kTakingPhoto;
    Send(pr);
    pr.result = as::kPhotoTaken;
    pr.photo_count = 1;
    Send(pr);
    pr.result = as::kPhotoSaved;
    pr.media_id = std::to_string(10000000 + n);
    Send(pr);
  }
}

void SimAnafi::SendAllSettings() {
  const auto& lo = cfg_.min_limits;
  const auto& hi = cfg_.max_limits;
  Send(as::MaxTiltChanged{float(limits_.max_tilt_deg), float(lo.max_tilt_deg),
                          float(hi.max_tilt_deg)});
  Send(as::MaxVerticalSpeedChanged{float(limits_.max_vertical_mps), float(lo.max_vertical_mps),
                                   float(hi.max_vertical_mps)});
  Send(as::MaxRotationSpeedChanged{float(limits_.max_rotation_dps), float(lo.max_rotation_dps),
                                   float(hi.max_rotation_dps)});
  // ardrone3.GPSSettingsState: the home is a setting. The world's origin is home.
  const sim::GeoOrigin& o = world_->config().origin;
  Send(as::HomeChanged{o.lat_deg, o.lon_deg, o.alt_m});
}

void SimAnafi::SendAllStates() {
  as::FlyingStateChanged f;
  f.state = state_;
  Send(f);
  const Telemetry t = world_->GetTelemetry();
  battery_pct_ = static_cast<int>(std::lround(100 * t.battery_frac));
  Send(as::BatteryStateChanged{static_cast<uint8_t>(std::clamp(battery_pct_, 0, 100))});
  as::NavigateHomeStateChanged h;
  h.state = home_state_;
  Send(h);
  SendPosition();
  SendNavdata();
  if (cfg_.skycontroller) Send(as::PilotingSourceChanged{source_});
  Send(as::AllStatesChanged{});
}

void SimAnafi::SendPosition() {
  const Telemetry t = world_->GetTelemetry();
  if (!position_valid_) {
    Send(as::PositionChanged{as::kPositionUnknown, as::kPositionUnknown, as::kPositionUnknown});
    return;
  }
  Send(as::PositionChanged{t.lat_deg, t.lon_deg, t.alt_abs_m});
}

void SimAnafi::SendNavdata() {
  const sim::DroneState& d = world_->drone();
  const Telemetry t = world_->GetTelemetry();
  // Tilt that holds the current body velocity (the same drag model as PCMD).
  const double c = std::cos(d.yaw), s = std::sin(d.yaw);
  const double fwd = d.vel.x() * c + d.vel.y() * s, lat = -d.vel.x() * s + d.vel.y() * c;
  as::AttitudeChanged a;
  a.roll = static_cast<float>(std::atan(cfg_.drag_per_s * lat / kG));
  a.pitch = static_cast<float>(-std::atan(cfg_.drag_per_s * fwd / kG));  // nose down flies forward
  a.yaw = static_cast<float>(sim::WrapPi(d.yaw));
  Send(a);
  Send(as::SpeedChanged{float(t.vn), float(t.ve), float(t.vd)});
  Send(as::AltitudeChanged{t.alt_rel_m});
  as::GimbalAttitude g;
  g.yaw_frame_of_reference = as::kFrameNone;
  g.pitch_frame_of_reference = as::kFrameAbsolute;
  g.roll_frame_of_reference = as::kFrameAbsolute;
  g.pitch_relative = static_cast<float>(d.gimbal_pitch_deg - a.pitch / kDeg);
  g.pitch_absolute = static_cast<float>(d.gimbal_pitch_deg);
  g.yaw_absolute = static_cast<float>(a.yaw / kDeg);
  Send(g);
}

void SimAnafi::Step(double dt) {
  {
    std::vector<std::function<void(sim::World*)>> faults;
    {
      std::lock_guard<std::mutex> lock(fault_mu_);
      faults.swap(faults_);
    }
    for (auto& f : faults) f(world_);
  }
  if (pilot_takeover_.exchange(false) && cfg_.skycontroller &&
      source_ != as::kPilotingSkyController) {
    source_ = as::kPilotingSkyController;
    EndMove(as::kMoveInterrupted);
    Send(as::PilotingSourceChanged{source_});
  }
  sim::DroneState& d = world_->mutable_drone();
  const double alt = d.altitude();
  Command cmd;
  switch (state_) {
    case as::kTakingOff:
      if (alt < cfg_.takeoff_alt_m) {
        cmd.vertical = static_cast<float>(-cfg_.climb_mps);
      } else {
        SetState(as::kHovering);
      }
      break;
    case as::kHovering:
    case as::kFlying: {
      if (home_state_ == as::kHomeInProgress) {
        const double n = d.pos.x(), e = d.pos.y(), r = std::hypot(n, e);
        if (r < 1.0) {
          home_state_ = as::kHomeAvailable;
          as::NavigateHomeStateChanged h;
          h.state = home_state_;
          h.reason = as::kReasonFinished;
          Send(h);
          SetState(as::kLanding);
          break;
        }
        const double v = std::min(cfg_.rth_speed_mps, r);
        const double vn = -n / r * v, ve = -e / r * v, c = std::cos(d.yaw), s = std::sin(d.yaw);
        cmd.forward = static_cast<float>(vn * c + ve * s);
        cmd.lateral = static_cast<float>(-vn * s + ve * c);
      } else if (moving_) {
        const Eigen::Vector3d err = move_target_ - d.pos;
        const double yaw_err = sim::WrapPi(move_yaw_target_ - d.yaw);
        if (err.norm() < 0.1 && std::abs(yaw_err) < 1 * kDeg) {
          EndMove(as::kMoveOk);
        } else {
          // Straight at the target at move_speed, slowing over the last metre.
          const Eigen::Vector3d v = err.normalized() * std::min(cfg_.move_speed_mps, err.norm());
          const double c = std::cos(d.yaw), s = std::sin(d.yaw);
          cmd.forward = static_cast<float>(v.x() * c + v.y() * s);
          cmd.lateral = static_cast<float>(-v.x() * s + v.y() * c);
          cmd.vertical = static_cast<float>(v.z());
          const double wmax = cfg_.move_yaw_dps * kDeg;
          cmd.yaw_rate = static_cast<float>(std::clamp(2.0 * yaw_err, -wmax, wmax));
        }
      } else if (world_->t() - pcmd_t_ <= cfg_.pcmd_timeout_s &&
                 source_ == as::kPilotingController) {
        cmd = as::CommandFromPcmd(pcmd_, limits_, cfg_.drag_per_s);
      }
      SetState(cmd.IsZero() ? as::kHovering : as::kFlying);
      break;
    }
    case as::kLanding:
      cmd.vertical = static_cast<float>(cfg_.descent_mps);
      break;
    case as::kEmergency:
      cmd.vertical = 100.f;  // motors off: falls as fast as the airframe model allows
      break;
    default:
      break;
  }
  applied_ = cmd;
  world_->Step(dt, cmd);
  now_ = world_->t();
  if (d.altitude() <= kSimGroundAltM && (state_ == as::kLanding || state_ == as::kEmergency)) {
    d.pos.z() = -0.5;
    d.vel.setZero();
    SetState(as::kLanded);
  }
  if (state_ == as::kLanded) {
    d.pos.z() = -0.5;  // stays on the ground, whatever the gusts
    d.vel.setZero();
  }
  if (!connected_) return;
  const double now = world_->t();
  if (now >= next_nav_) {
    SendNavdata();
    next_nav_ = now + 1.0 / cfg_.navdata_hz - 1e-9;
  }
  if (now >= next_pos_) {
    SendPosition();
    next_pos_ = now + 1.0 / cfg_.position_hz - 1e-9;
  }
  const int pct = static_cast<int>(std::lround(100 * world_->drone().battery));
  if (pct != battery_pct_) {
    battery_pct_ = pct;
    Send(as::BatteryStateChanged{static_cast<uint8_t>(std::clamp(pct, 0, 100))});
  }
  endpoint_->Tick(now);  // retries of unacknowledged events, pings
}

void SimAnafi::Run(const std::atomic<bool>& stop, double rate_hz) {
  RunPaced(
      stop, rate_hz, [this](int wait_ms) { Service(wait_ms); }, [this](double dt) { Step(dt); });
}

}  // namespace doac
