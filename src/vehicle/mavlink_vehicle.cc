#include "vehicle/mavlink_vehicle.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "core/error.h"
#include "vehicle/autopilot_modes.h"

namespace doac {
namespace mv = mavlink;

MavlinkVehicleConfig MavlinkVehicleFromConfig(const Json& config) {
  const Json& s = GetSection(config, "vehicle", "");
  const std::string w = "vehicle";
  MavlinkVehicleConfig c;
  c.sysid = GetInt(s, "sysid", c.sysid, w);
  c.compid = GetInt(s, "compid", c.compid, w);
  if (c.sysid < 1 || c.sysid > 255) throw Error("vehicle.sysid: must be 1..255");
  if (c.compid < 1 || c.compid > 255) throw Error("vehicle.compid: must be 1..255");
  c.setpoint_hz = GetNumber(s, "setpoint_hz", c.setpoint_hz, w);
  if (c.setpoint_hz < 10 || c.setpoint_hz > 100) {
    throw Error("vehicle.setpoint_hz: must be 10..100 (autopilots need >= 10 Hz)");
  }
  c.setpoint_timeout_s = GetNumber(s, "setpoint_timeout_s", c.setpoint_timeout_s, w);
  // One key for the link timeout: the safety layer's.
  c.heartbeat_timeout_s = GetNumber(GetSection(config, "safety", ""), "heartbeat_timeout_s",
                                    c.heartbeat_timeout_s, "safety");
  c.command_timeout_s = GetNumber(s, "command_timeout_s", c.command_timeout_s, w);
  c.takeoff_climb_mps = GetNumber(s, "takeoff_climb_mps", c.takeoff_climb_mps, w);
  c.frame = GetString(s, "frame", c.frame, w);
  c.gimbal_pitch_deg = GetNumber(s, "gimbal_pitch_deg", c.gimbal_pitch_deg, w);
  if (!(c.gimbal_pitch_deg >= -90 && c.gimbal_pitch_deg <= 0)) {
    throw Error(w + ".gimbal_pitch_deg: must be in [-90, 0]");
  }
  if (c.frame != "body_offset_ned" && c.frame != "body_ned") {
    throw Error("vehicle.frame: expected body_offset_ned or body_ned, got \"" + c.frame + "\"");
  }
  if (!(c.setpoint_timeout_s > 0) || !(c.heartbeat_timeout_s > 0) || !(c.command_timeout_s > 0) ||
      !(c.takeoff_climb_mps > 0)) {
    throw Error("vehicle: timeouts and takeoff_climb_mps must be > 0");
  }
  return c;
}

MavlinkVehicle::MavlinkVehicle(const std::string& udp_url, const MavlinkVehicleConfig& cfg,
                               std::function<double()> clock)
    : cfg_(cfg),
      clock_(clock ? std::move(clock) : std::function<double()>(MonotonicSeconds)),
      link_(std::make_unique<mv::UdpLink>(udp_url, static_cast<uint8_t>(cfg.sysid),
                                          static_cast<uint8_t>(cfg.compid))) {
  t0_ = clock_();
  tel_.battery_frac = NAN;  // unknown until SYS_STATUS says
  rx_ = std::thread([this] { RxLoop(); });
  tx_ = std::thread([this] { TxLoop(); });
}

MavlinkVehicle::~MavlinkVehicle() {
  {
    // Leave the aircraft holding still rather than flying the last setpoint.
    std::lock_guard<std::mutex> lock(mu_);
    cmd_ = Command{};
  }
  bool streaming;
  mv::SetPositionTargetLocalNed sp;
  {
    std::lock_guard<std::mutex> lock(mu_);
    streaming = stream_ == Stream::kOn && target_sys_ != 0;
    sp = Setpoint(Command{}, clock_());
  }
  if (streaming) link_->Send(sp);
  stop_ = true;
  cv_.notify_all();
  if (rx_.joinable()) rx_.join();
  if (tx_.joinable()) tx_.join();
}

void MavlinkVehicle::RxLoop() {
  while (!stop_) {
    for (const auto& r : link_->Poll(50)) {
      Handle(r);
      ++received_;
    }
  }
}

void MavlinkVehicle::Handle(const mv::Received& r) {
  std::lock_guard<std::mutex> lock(mu_);
  const double now = clock_();
  tel_.t = now - t0_;
  if (auto* hb = std::get_if<mv::Heartbeat>(&r.msg)) {
    // Only vehicles: ignore other ground stations and cameras.
    if (hb->type == mv::kMavTypeGcs || hb->autopilot == mv::kMavAutopilotInvalid) return;
    if (target_sys_ == 0) {
      target_sys_ = r.frame.sysid;
      target_comp_ = r.frame.compid;
    }
    if (r.frame.sysid != target_sys_) return;
    autopilot_ = hb->autopilot;
    status_.last_heartbeat_s = now;
    status_.armed = hb->base_mode & mv::kModeFlagSafetyArmed;
    status_.mode = ModeName(hb->autopilot, hb->custom_mode);
    const bool was_in_control = status_.in_control;
    status_.in_control = IsControlMode(hb->autopilot, hb->custom_mode);
    // The autopilot left OFFBOARD / GUIDED (a pilot's switch, its own
    // failsafe): stop streaming at once, so nothing doac sends can pull it
    // back; only StartOffboard (a re-engage) restarts it.
    if (was_in_control && !status_.in_control && stream_ == Stream::kOn) {
      stream_ = Stream::kStopped;
      cmd_ = Command{};
    }
    cv_.notify_all();
    return;
  }
  if (target_sys_ != 0 && r.frame.sysid != target_sys_) return;
  if (auto* g = std::get_if<mv::GlobalPositionInt>(&r.msg)) {
    tel_.has_gps = true;
    gps_t_ = now;
    tel_.lat_deg = g->lat * 1e-7;
    tel_.lon_deg = g->lon * 1e-7;
    tel_.alt_abs_m = g->alt * 1e-3;
    tel_.alt_rel_m = g->relative_alt * 1e-3;
    if (g->hdg != 65535) tel_.yaw_rad = g->hdg * 1e-2 * M_PI / 180.0;
  } else if (auto* l = std::get_if<mv::LocalPositionNed>(&r.msg)) {
    tel_.has_local = true;
    local_t_ = now;
    tel_.north_m = l->x, tel_.east_m = l->y, tel_.down_m = l->z;
    tel_.vn = l->vx, tel_.ve = l->vy, tel_.vd = l->vz;
    // Without a global position the local frame is the only altitude.
    if (!tel_.has_gps) tel_.alt_rel_m = -l->z;
  } else if (auto* a = std::get_if<mv::Attitude>(&r.msg)) {
    double yaw = a->yaw;  // -pi..pi; doac uses 0..2pi, clockwise from north
    if (yaw < 0) yaw += 2 * M_PI;
    tel_.yaw_rad = yaw;
  } else if (auto* s = std::get_if<mv::SysStatus>(&r.msg)) {
    if (s->battery_remaining >= 0) tel_.battery_frac = s->battery_remaining / 100.0;
  } else if (auto* ack = std::get_if<mv::CommandAck>(&r.msg)) {
    acks_[ack->command] = ack->result;
    cv_.notify_all();
  }
}

void MavlinkVehicle::TxLoop() {
  using namespace std::chrono;
  const auto period = duration<double>(1.0 / cfg_.setpoint_hz);
  auto next = steady_clock::now();
  double last_hb = -1e9;
  while (!stop_) {
    const double wall = MonotonicSeconds();
    if (wall - last_hb >= 1.0) {
      mv::Heartbeat hb;
      hb.type = mv::kMavTypeGcs;
      hb.autopilot = mv::kMavAutopilotInvalid;
      hb.system_status = mv::kMavStateActive;
      link_->Send(hb);
      last_hb = wall;
    }
    const double now = clock_();
    mv::SetPositionTargetLocalNed sp;
    bool send = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stream_ == Stream::kOn && target_sys_ != 0) {
        // A caller that went quiet gets a hover, not its last velocity.
        sp = Setpoint(now - cmd_time_ <= cfg_.setpoint_timeout_s ? cmd_ : Command{}, now);
        send = true;
      }
    }
    if (send && link_->Send(sp)) ++setpoints_sent_;
    next += duration_cast<steady_clock::duration>(period);
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_until(lock, next, [this] { return stop_.load(); });
  }
}

mv::SetPositionTargetLocalNed MavlinkVehicle::Setpoint(const Command& c, double now) const {
  mv::SetPositionTargetLocalNed sp;
  sp.time_boot_ms = static_cast<uint32_t>(std::max(0.0, now - t0_) * 1000);
  sp.vx = c.forward, sp.vy = c.lateral, sp.vz = c.vertical, sp.yaw_rate = c.yaw_rate;
  sp.type_mask = mv::kTypeMaskVelocityYawRate;
  sp.target_system = target_sys_;
  sp.target_component = target_comp_;
  sp.coordinate_frame = cfg_.frame == "body_ned" ? mv::kFrameBodyNed : mv::kFrameBodyOffsetNed;
  return sp;
}

Telemetry MavlinkVehicle::GetTelemetry() {
  std::lock_guard<std::mutex> lock(mu_);
  Telemetry t = tel_;
  const double now = clock_();
  t.t = now - t0_;
  // A position that stopped coming is no position (the supervisor holds).
  if (now - gps_t_ > cfg_.position_timeout_s) t.has_gps = false;
  if (now - local_t_ > cfg_.position_timeout_s) t.has_local = false;
  t.gimbal_pitch_deg = cfg_.gimbal_pitch_deg;
  return t;
}

VehicleStatus MavlinkVehicle::GetStatus() {
  std::lock_guard<std::mutex> lock(mu_);
  VehicleStatus s = status_;
  s.streaming = stream_ == Stream::kOn;
  s.connected = status_.last_heartbeat_s >= 0 &&
                clock_() - status_.last_heartbeat_s <= cfg_.heartbeat_timeout_s;
  return s;
}

void MavlinkVehicle::SendVelocity(const Command& cmd) {
  mv::SetPositionTargetLocalNed sp;
  bool send;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stream_ == Stream::kStopped) return;  // only StartOffboard restarts it
    // Before any StartOffboard the first setpoint starts the stream, so a
    // pilot can hand over by switching the autopilot to OFFBOARD / GUIDED.
    stream_ = Stream::kOn;
    cmd_ = cmd;
    cmd_time_ = clock_();
    send = target_sys_ != 0;
    sp = Setpoint(cmd, cmd_time_);
  }
  // Out at once (lowest latency); the stream thread repeats it at setpoint_hz.
  if (send && link_->Send(sp)) ++setpoints_sent_;
}

VehicleResult MavlinkVehicle::StartOffboard() {
  std::lock_guard<std::mutex> lock(mu_);
  stream_ = Stream::kOn;
  cmd_ = Command{};
  cmd_time_ = clock_();
  return VehicleResult::Ok();
}

VehicleResult MavlinkVehicle::StopOffboard() {
  std::lock_guard<std::mutex> lock(mu_);
  stream_ = Stream::kStopped;
  cmd_ = Command{};
  return VehicleResult::Ok();
}

bool MavlinkVehicle::WaitConnected(double timeout_s) {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] {
    return status_.last_heartbeat_s >= 0 || stop_;
  }) && status_.last_heartbeat_s >= 0;
}

void MavlinkVehicle::SendCommand(uint16_t command, const float (&params)[7], uint8_t target_comp) {
  mv::CommandLong c;
  for (int i = 0; i < 7; ++i) c.param[i] = params[i];
  c.command = command;
  {
    std::lock_guard<std::mutex> lock(mu_);
    c.target_system = target_sys_;
  }
  c.target_component = target_comp;
  link_->Send(c);
}

namespace {

std::string CommandName(uint16_t command) {
  switch (command) {
    case mv::kCmdNavReturnToLaunch:
      return "NAV_RETURN_TO_LAUNCH";
    case mv::kCmdNavLand:
      return "NAV_LAND";
    case mv::kCmdNavTakeoff:
      return "NAV_TAKEOFF";
    case mv::kCmdDoSetMode:
      return "DO_SET_MODE";
    case mv::kCmdComponentArmDisarm:
      return "COMPONENT_ARM_DISARM";
    default:
      return "COMMAND " + std::to_string(command);
  }
}

VehicleResult FromMavResult(uint16_t command, int result) {
  const std::string name = CommandName(command);
  switch (result) {
    case mv::kResultAccepted:
      return VehicleResult::Ok();
    case mv::kResultTemporarilyRejected:
      return VehicleResult::Fail(VehicleResult::kTemporarilyRejected,
                                 name + " temporarily rejected by the autopilot");
    case mv::kResultDenied:
      return VehicleResult::Fail(VehicleResult::kDenied, name + " denied by the autopilot");
    case mv::kResultUnsupported:
      return VehicleResult::Fail(VehicleResult::kDenied, name + " unsupported by the autopilot");
    case mv::kResultFailed:
      return VehicleResult::Fail(VehicleResult::kDenied, name + " failed on the autopilot");
    case mv::kResultCancelled:
      return VehicleResult::Fail(VehicleResult::kDenied, name + " cancelled by the autopilot");
    default:
      return VehicleResult::Fail(VehicleResult::kDenied,
                                 name + " answered with MAV_RESULT " + std::to_string(result));
  }
}

}  // namespace

VehicleResult MavlinkVehicle::CommandAndWait(uint16_t command, const float (&params)[7]) {
  using SteadyClock = std::chrono::steady_clock;
  const std::string name = CommandName(command);
  uint8_t comp;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (target_sys_ == 0) {
      return VehicleResult::Fail(VehicleResult::kNoLink, name + ": no vehicle heard yet");
    }
    acks_.erase(command);
    comp = target_comp_;
  }
  const auto per_try = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(cfg_.command_timeout_s));
  const auto cap = SteadyClock::now() + std::chrono::seconds(30);
  bool in_progress = false;
  for (int attempt = 0; attempt < 3 && !in_progress; ++attempt) {
    mv::CommandLong c;
    for (int i = 0; i < 7; ++i) c.param[i] = params[i];
    c.command = command;
    c.confirmation = static_cast<uint8_t>(attempt);
    {
      std::lock_guard<std::mutex> lock(mu_);
      c.target_system = target_sys_;
    }
    c.target_component = comp;
    link_->Send(c);
    auto deadline = SteadyClock::now() + per_try;
    std::unique_lock<std::mutex> lock(mu_);
    while (true) {
      if (!cv_.wait_until(lock, std::min(deadline, cap),
                          [&] { return acks_.count(command) > 0 || stop_; }) ||
          stop_) {
        break;  // silent: resend, unless the command is already running
      }
      const int result = acks_[command];
      acks_.erase(command);
      if (result != mv::kResultInProgress) return FromMavResult(command, result);
      in_progress = true;  // never resend a running command; wait longer
      deadline = SteadyClock::now() + per_try;
    }
  }
  if (in_progress) {
    return VehicleResult::Fail(VehicleResult::kInProgress,
                               name + " still in progress when doac stopped waiting");
  }
  if (!GetStatus().connected) {
    return VehicleResult::Fail(VehicleResult::kNoLink, name + ": no answer and no heartbeat");
  }
  return VehicleResult::Fail(
      VehicleResult::kTimeout,
      name + ": no COMMAND_ACK after 3 tries of " + std::to_string(cfg_.command_timeout_s) + " s");
}

VehicleResult MavlinkVehicle::SetControlMode() {
  const bool ardupilot = autopilot_ == mv::kMavAutopilotArdupilot;
  float p[7] = {mv::kModeFlagCustomModeEnabled, 0, 0, 0, 0, 0, 0};
  p[1] = ardupilot ? static_cast<float>(kCopterGuided) : static_cast<float>(kPx4MainOffboard);
  return CommandAndWait(mv::kCmdDoSetMode, p);
}

VehicleResult MavlinkVehicle::Engage() {
  if (!WaitConnected(5.0)) {
    return VehicleResult::Fail(VehicleResult::kNoLink, "no vehicle heartbeat within 5 s");
  }
  // Setpoints first: PX4 only enters offboard with a live stream (> 2 Hz).
  StartOffboard();
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  if (VehicleResult r = SetControlMode(); !r) return r;
  if (!GetStatus().armed) {
    const float arm[7] = {1, 0, 0, 0, 0, 0, 0};
    if (VehicleResult r = CommandAndWait(mv::kCmdComponentArmDisarm, arm); !r) return r;
  }
  return VehicleResult::Ok();
}

VehicleResult MavlinkVehicle::BeginClimb(double alt_m) {
  if (autopilot_ != mv::kMavAutopilotArdupilot) return VehicleResult::Ok();
  // ArduCopter GUIDED leaves the ground only through its own take-off.
  const float to[7] = {0, 0, 0, 0, 0, 0, static_cast<float>(alt_m)};
  return CommandAndWait(mv::kCmdNavTakeoff, to);
}

VehicleResult MavlinkVehicle::HoldPosition() {
  const bool ardupilot = autopilot_ == mv::kMavAutopilotArdupilot;
  float p[7] = {mv::kModeFlagCustomModeEnabled, 0, 0, 0, 0, 0, 0};
  if (ardupilot) {
    p[1] = static_cast<float>(kCopterLoiter);
  } else {
    p[1] = static_cast<float>(kPx4MainAuto);
    p[2] = static_cast<float>(kPx4SubAutoLoiter);
  }
  VehicleResult r = CommandAndWait(mv::kCmdDoSetMode, p);
  if (r) StopOffboard();
  return r;
}

VehicleResult MavlinkVehicle::Land() {
  const float p[7] = {0, 0, 0, 0, NAN, NAN, 0};
  VehicleResult r = CommandAndWait(mv::kCmdNavLand, p);
  if (r) StopOffboard();
  return r;
}

VehicleResult MavlinkVehicle::ReturnToLaunch() {
  const float p[7] = {0, 0, 0, 0, 0, 0, 0};
  VehicleResult r = CommandAndWait(mv::kCmdNavReturnToLaunch, p);
  if (r) StopOffboard();
  return r;
}

void MavlinkVehicle::TriggerCamera() {
  uint8_t comp;
  {
    std::lock_guard<std::mutex> lock(mu_);
    comp = target_comp_;
  }
  if (autopilot_ == mv::kMavAutopilotArdupilot) {
    const float p[7] = {0, 0, 0, 0, 1, 0, 0};  // param5 = 1: shoot
    SendCommand(mv::kCmdDoDigicamControl, p, comp);
  } else {
    const float p[7] = {0, 0, 1, 0, 0, 0, 0};  // one image, no interval
    SendCommand(mv::kCmdImageStartCapture, p, comp);
  }
}

}  // namespace doac
