#include "vehicle/anafi_vehicle.h"

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/geo.h"

namespace doac {
namespace as = arsdk;
namespace {

constexpr int kTiltKnown = 1, kVerticalKnown = 2, kRotationKnown = 4, kAllLimits = 7;

bool Airborne(int32_t s) { return s == as::kHovering || s == as::kFlying; }

}  // namespace

AnafiVehicleConfig AnafiVehicleFromConfig(const Json& config) {
  const Json& v = GetSection(config, "vehicle", "");
  const Json& s = GetSection(v, "anafi", "vehicle");
  const std::string w = "vehicle.anafi";
  AnafiVehicleConfig c;
  c.controller_name = GetString(s, "controller_name", c.controller_name, w);
  c.d2c_port = GetInt(s, "d2c_port", c.d2c_port, w);
  c.pcmd_hz = GetNumber(s, "pcmd_hz", c.pcmd_hz, w);
  c.setpoint_timeout_s = GetNumber(s, "setpoint_timeout_s", c.setpoint_timeout_s, w);
  // One key per concept: the link timeout is the safety layer's heartbeat
  // timeout, the camera mount the vehicle's.
  c.link_timeout_s = GetNumber(GetSection(config, "safety", ""), "heartbeat_timeout_s",
                               c.link_timeout_s, "safety");
  c.connect_timeout_s = GetNumber(s, "connect_timeout_s", c.connect_timeout_s, w);
  c.takeoff_timeout_s = GetNumber(s, "takeoff_timeout_s", c.takeoff_timeout_s, w);
  c.command_timeout_s = GetNumber(s, "command_timeout_s", c.command_timeout_s, w);
  c.drag_per_s = GetNumber(s, "drag_per_s", c.drag_per_s, w);
  c.max_tilt_deg = GetNumber(s, "max_tilt_deg", c.max_tilt_deg, w);
  c.max_vertical_speed_mps = GetNumber(s, "max_vertical_speed_mps", c.max_vertical_speed_mps, w);
  c.max_rotation_speed_dps = GetNumber(s, "max_rotation_speed_dps", c.max_rotation_speed_dps, w);
  c.gimbal_pitch_deg = GetNumber(v, "gimbal_pitch_deg", c.gimbal_pitch_deg, "vehicle");
  c.link.ack_timeout_s = GetNumber(s, "ack_timeout_s", c.link.ack_timeout_s, w);
  c.link.max_retries = GetInt(s, "max_retries", c.link.max_retries, w);
  if (c.d2c_port < 0 || c.d2c_port > 65535) throw Error(w + ".d2c_port: must be 0..65535");
  if (c.pcmd_hz < 10 || c.pcmd_hz > 50) throw Error(w + ".pcmd_hz: must be 10..50");
  if (!(c.setpoint_timeout_s > 0) || !(c.link_timeout_s > 0) || !(c.connect_timeout_s > 0) ||
      !(c.takeoff_timeout_s > 0) || !(c.command_timeout_s > 0) || !(c.link.ack_timeout_s > 0)) {
    throw Error(w + ": timeouts must be > 0");
  }
  if (!(c.drag_per_s > 0)) throw Error(w + ".drag_per_s: must be > 0");
  if (c.link.max_retries < 0) throw Error(w + ".max_retries: must be >= 0");
  if (c.max_tilt_deg < 0 || c.max_vertical_speed_mps < 0 || c.max_rotation_speed_dps < 0) {
    throw Error(w + ": max_* settings must be >= 0 (0 keeps the drone's own)");
  }
  if (!(c.gimbal_pitch_deg >= -90 && c.gimbal_pitch_deg <= 0)) {
    throw Error("vehicle.gimbal_pitch_deg: must be in [-90, 0]");
  }
  return c;
}

std::unique_ptr<Vehicle> OpenAnafiVehicle(const std::string& url, const Json& config) {
  const std::string what = "--vehicle " + url;
  if (url.rfind("anafi:", 0) != 0) throw Error(what + ": expected anafi:HOST[:PORT]");
  const as::HostPort hp = as::ParseHostPort(url.substr(6), 44444, what);
  if (hp.host.empty() || hp.port == 0) throw Error(what + ": expected anafi:HOST[:PORT]");
  return std::make_unique<AnafiVehicle>(hp.host, hp.port, AnafiVehicleFromConfig(config));
}

AnafiVehicle::AnafiVehicle(const std::string& host, int discovery_port,
                           const AnafiVehicleConfig& cfg, std::function<double()> clock)
    : cfg_(cfg), clock_(clock ? std::move(clock) : std::function<double()>(MonotonicSeconds)) {
  socket_ = std::make_unique<as::UdpSocket>(cfg_.d2c_port);
  as::DiscoveryRequest req;
  req.controller_name = cfg_.controller_name;
  req.d2c_port = socket_->port();
  const as::DiscoveryReply reply = as::Discover(host, discovery_port, req, cfg_.connect_timeout_s);
  socket_->SetPeer(host, reply.c2d_port);
  drone_host_ = socket_->peer_host();
  endpoint_ =
      std::make_unique<as::Endpoint>(as::Role::kController, cfg_.link,
                                     [this](const std::vector<uint8_t>& d) { socket_->Send(d); });
  t0_ = clock_();
  tel_.battery_frac = NAN;  // unknown until the drone says
  tel_.gimbal_pitch_deg = cfg_.gimbal_pitch_deg;
  const double now = MonotonicSeconds();
  endpoint_->Send(as::AllSettings{}, now);
  endpoint_->Send(as::AllStates{}, now);
  if (cfg_.max_tilt_deg > 0) endpoint_->Send(as::SetMaxTilt{float(cfg_.max_tilt_deg)}, now);
  if (cfg_.max_vertical_speed_mps > 0) {
    endpoint_->Send(as::SetMaxVerticalSpeed{float(cfg_.max_vertical_speed_mps)}, now);
  }
  if (cfg_.max_rotation_speed_dps > 0) {
    endpoint_->Send(as::SetMaxRotationSpeed{float(cfg_.max_rotation_speed_dps)}, now);
  }
  rx_ = std::thread([this] { RxLoop(); });
  tx_ = std::thread([this] { TxLoop(); });
}

AnafiVehicle::~AnafiVehicle() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    cmd_ = Command{};
    streaming_ = false;
  }
  SendPcmd(as::Pcmd{});  // leave the drone holding still, not flying the last setpoint
  stop_ = true;
  cv_.notify_all();
  if (rx_.joinable()) rx_.join();
  if (tx_.joinable()) tx_.join();
}

void AnafiVehicle::RxLoop() {
  while (!stop_) {
    for (const as::Datagram& d : socket_->Receive(50)) {
      if (d.host != drone_host_) continue;  // only the drone we connected to
      const auto msgs = endpoint_->Receive(d.bytes.data(), d.bytes.size(), MonotonicSeconds());
      {
        std::lock_guard<std::mutex> lock(mu_);
        last_rx_ = clock_();
        for (const as::Message& m : msgs) Handle(m);
      }
      cv_.notify_all();
      ++datagrams_received_;
    }
  }
}

void AnafiVehicle::Handle(const as::Message& m) {
  tel_.t = clock_() - t0_;
  auto update_local = [this] {
    if (!tel_.has_gps || !have_home_) return;
    GeoToLocal(home_lat_, home_lon_, tel_.lat_deg, tel_.lon_deg, &tel_.north_m, &tel_.east_m);
    tel_.has_local = true;
  };
  if (auto* p = std::get_if<as::PositionChanged>(&m)) {
    const bool fix = std::abs(p->latitude) <= 90 && std::abs(p->longitude) <= 180;
    if (fix) {
      tel_.has_gps = true;
      tel_.lat_deg = p->latitude, tel_.lon_deg = p->longitude, tel_.alt_abs_m = p->altitude;
      update_local();
    } else {  // 500: the fix is lost; the last position is no position
      tel_.has_gps = false;
      tel_.has_local = false;
    }
  } else if (auto* h = std::get_if<as::HomeChanged>(&m)) {
    if (std::abs(h->latitude) <= 90 && std::abs(h->longitude) <= 180) {
      home_lat_ = h->latitude, home_lon_ = h->longitude;
      have_home_ = true;
      update_local();
    }
  } else if (auto* a = std::get_if<as::AltitudeChanged>(&m)) {
    tel_.alt_rel_m = a->altitude;
    tel_.down_m = -a->altitude;
  } else if (auto* s = std::get_if<as::SpeedChanged>(&m)) {
    tel_.vn = s->speed_x, tel_.ve = s->speed_y, tel_.vd = s->speed_z;
  } else if (auto* at = std::get_if<as::AttitudeChanged>(&m)) {
    double yaw = at->yaw;  // -pi..pi; doac uses 0..2pi, clockwise from north
    if (yaw < 0) yaw += 2 * M_PI;
    tel_.yaw_rad = yaw;
  } else if (auto* b = std::get_if<as::BatteryStateChanged>(&m)) {
    tel_.battery_frac = std::min(100, static_cast<int>(b->percent)) / 100.0;
  } else if (auto* g = std::get_if<as::GimbalAttitude>(&m)) {
    if (g->gimbal_id == 0 && std::isfinite(g->pitch_absolute)) {
      tel_.gimbal_pitch_deg = std::clamp<double>(g->pitch_absolute, -90, 90);
      gimbal_known_ = true;
    }
  } else if (auto* f = std::get_if<as::FlyingStateChanged>(&m)) {
    flying_state_ = f->state;
  } else if (auto* n = std::get_if<as::NavigateHomeStateChanged>(&m)) {
    home_state_ = n->state;
  } else if (auto* ps = std::get_if<as::PilotingSourceChanged>(&m)) {
    piloting_source_ = ps->source;
  } else if (std::holds_alternative<as::AllStatesChanged>(m)) {
    all_states_ = true;
  } else if (auto* t = std::get_if<as::MaxTiltChanged>(&m)) {
    if (t->current > 0) limits_.max_tilt_deg = t->current, limits_known_ |= kTiltKnown;
  } else if (auto* v = std::get_if<as::MaxVerticalSpeedChanged>(&m)) {
    if (v->current > 0) limits_.max_vertical_mps = v->current, limits_known_ |= kVerticalKnown;
  } else if (auto* r = std::get_if<as::MaxRotationSpeedChanged>(&m)) {
    if (r->current > 0) limits_.max_rotation_dps = r->current, limits_known_ |= kRotationKnown;
  } else if (auto* ph = std::get_if<as::PhotoProgress>(&m)) {
    if (ph->result == as::kPhotoSaved) ++photos_saved_;
  }
}

as::Pcmd AnafiVehicle::PcmdNow(double now) {
  const bool fresh = now - cmd_time_ <= cfg_.setpoint_timeout_s;
  const bool link = last_rx_ >= 0 && now - last_rx_ <= cfg_.link_timeout_s;
  const bool pilot = piloting_source_ == as::kPilotingSkyController;  // the sticks fly
  if (!streaming_ || !fresh || !link || pilot || !Airborne(flying_state_) ||
      limits_known_ != kAllLimits) {
    return as::Pcmd{};
  }
  bool saturated = false;
  as::Pcmd p = as::PcmdFromCommand(cmd_, limits_, cfg_.drag_per_s, &saturated);
  if (saturated) ++pcmd_saturated_;
  return p;
}

void AnafiVehicle::SendPcmd(const as::Pcmd& pcmd) {
  as::Pcmd p = pcmd;
  {
    std::lock_guard<std::mutex> lock(mu_);
    // Low 24 bits: milliseconds; high 8 bits: a sequence number (ardrone3.xml).
    const uint32_t ms = static_cast<uint32_t>(std::max(0.0, MonotonicSeconds()) * 1000);
    p.timestamp_and_seq = (ms & 0xFFFFFFu) | static_cast<uint32_t>(pcmd_seq_++) << 24;
  }
  endpoint_->Send(p, MonotonicSeconds());
  ++pcmd_sent_;
}

void AnafiVehicle::TxLoop() {
  using namespace std::chrono;
  const auto period = duration<double>(1.0 / cfg_.pcmd_hz);
  auto next = steady_clock::now();
  while (!stop_) {
    as::Pcmd p;
    {
      std::lock_guard<std::mutex> lock(mu_);
      p = PcmdNow(clock_());
    }
    SendPcmd(p);
    endpoint_->Tick(MonotonicSeconds());  // retries and pings
    next += duration_cast<steady_clock::duration>(period);
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_until(lock, next, [this] { return stop_.load(); });
  }
}

Telemetry AnafiVehicle::GetTelemetry() {
  std::lock_guard<std::mutex> lock(mu_);
  Telemetry t = tel_;
  t.t = clock_() - t0_;
  return t;
}

VehicleStatus AnafiVehicle::GetStatus() {
  std::lock_guard<std::mutex> lock(mu_);
  VehicleStatus s;
  s.last_heartbeat_s = last_rx_;
  s.connected = last_rx_ >= 0 && clock_() - last_rx_ <= cfg_.link_timeout_s;
  s.armed = flying_state_ >= 0 && flying_state_ != as::kLanded && flying_state_ != as::kEmergency;
  const bool pilot = piloting_source_ == as::kPilotingSkyController;
  s.in_control = Airborne(flying_state_) && streaming_ && !pilot;
  s.streaming = !stopped_;
  s.mode =
      std::string(as::FlyingStateName(flying_state_)) + (pilot ? ", SkyController sticks" : "");
  return s;
}

void AnafiVehicle::SendVelocity(const Command& cmd) {
  as::Pcmd p;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_) return;  // only StartOffboard streams again
    cmd_ = cmd;
    cmd_time_ = clock_();
    streaming_ = true;
    p = PcmdNow(cmd_time_);
  }
  SendPcmd(p);  // out at once (lowest latency); the stream repeats it at pcmd_hz
}

VehicleResult AnafiVehicle::StartOffboard() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = false;
  streaming_ = true;
  cmd_ = Command{};
  cmd_time_ = clock_();
  return VehicleResult::Ok();
}

VehicleResult AnafiVehicle::StopOffboard() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = true;
  streaming_ = false;  // the stream carries zero PCMD (flag 0): hold
  cmd_ = Command{};
  return VehicleResult::Ok();
}

VehicleResult AnafiVehicle::HoldPosition() { return StopOffboard(); }

void AnafiVehicle::TriggerCamera() {
  as::TakePhoto t;
  t.cam_id = 0;
  endpoint_->Send(t, MonotonicSeconds());
}

bool AnafiVehicle::WaitFor(const std::function<bool()>& pred, double timeout_s) {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] {
    return pred() || stop_;
  }) && pred();
}

bool AnafiVehicle::WaitConnected(double timeout_s) {
  return WaitFor(
      [this] {
        return limits_known_ == kAllLimits && flying_state_ >= 0 && all_states_ && last_rx_ >= 0 &&
               clock_() - last_rx_ <= cfg_.link_timeout_s;
      },
      timeout_s);
}

as::PilotingLimits AnafiVehicle::limits() const {
  std::lock_guard<std::mutex> lock(mu_);
  return limits_;
}

int32_t AnafiVehicle::flying_state() const {
  std::lock_guard<std::mutex> lock(mu_);
  return flying_state_;
}

int32_t AnafiVehicle::piloting_source() const {
  std::lock_guard<std::mutex> lock(mu_);
  return piloting_source_;
}

VehicleResult AnafiVehicle::Engage() {
  if (!WaitConnected(cfg_.connect_timeout_s)) {
    return VehicleResult::Fail(VehicleResult::kNoLink,
                               "anafi: no link or no piloting limits within " +
                                   std::to_string(cfg_.connect_timeout_s) + " s");
  }
  const int32_t state = flying_state();
  if (state != as::kLanded && state != as::kTakingOff && !Airborne(state)) {
    return VehicleResult::Fail(VehicleResult::kDenied, std::string("anafi: the drone is ") +
                                                           as::FlyingStateName(state) +
                                                           ": not ours to take over");
  }
  // The piloting source, unless it is known to be ours: a SkyController in
  // the loop answers (and must grant it when its sticks have it); a drone on
  // direct Wi-Fi has no SkyController and ignores the command.
  const int32_t source = piloting_source();
  if (source != as::kPilotingController) {
    endpoint_->Send(as::SetPilotingSource{as::kPilotingController}, MonotonicSeconds());
  }
  if (source == as::kPilotingSkyController) {
    if (!WaitFor([this] { return piloting_source_ == as::kPilotingController; },
                 cfg_.command_timeout_s)) {
      return VehicleResult::Fail(VehicleResult::kDenied,
                                 "anafi: the SkyController kept the piloting source (its pilot "
                                 "has the sticks)");
    }
  }
  return StartOffboard();
}

VehicleResult AnafiVehicle::BeginClimb(double alt_m) {
  (void)alt_m;  // TakeOff has no height: RunTakeoff climbs the rest with PCMD
  if (flying_state() == as::kLanded) {
    endpoint_->Send(as::TakeOff{}, MonotonicSeconds());
    // Accepted: the drone says it is taking off (or already airborne).
    if (!WaitFor([this] { return flying_state_ != as::kLanded; }, cfg_.command_timeout_s)) {
      return VehicleResult::Fail(VehicleResult::kDenied, "anafi: TakeOff ignored");
    }
  }
  if (!WaitFor([this] { return Airborne(flying_state_); }, cfg_.takeoff_timeout_s)) {
    return VehicleResult::Fail(VehicleResult::kTimeout, "anafi: not hovering after TakeOff");
  }
  return VehicleResult::Ok();
}

VehicleResult AnafiVehicle::Land() {
  StopOffboard();
  endpoint_->Send(as::Landing{}, MonotonicSeconds());
  if (WaitFor([this] { return flying_state_ == as::kLanding || flying_state_ == as::kLanded; },
              cfg_.command_timeout_s)) {
    return VehicleResult::Ok();
  }
  return VehicleResult::Fail(
      GetStatus().connected ? VehicleResult::kTimeout : VehicleResult::kNoLink,
      "anafi: Landing not reported");
}

VehicleResult AnafiVehicle::ReturnToLaunch() {
  StopOffboard();  // a zero PCMD (flag 0) lets the return start
  as::NavigateHome n;
  n.start = 1;
  endpoint_->Send(n, MonotonicSeconds());
  if (WaitFor(
          [this] { return home_state_ == as::kHomeInProgress || home_state_ == as::kHomePending; },
          cfg_.command_timeout_s)) {
    return VehicleResult::Ok();
  }
  return VehicleResult::Fail(
      GetStatus().connected ? VehicleResult::kTimeout : VehicleResult::kNoLink,
      "anafi: NavigateHome not reported");
}

}  // namespace doac
