#include "vehicle/wildbridge_vehicle.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/geo.h"

namespace doac {
namespace wb = wildbridge;

WildbridgeVehicleConfig WildbridgeVehicleFromConfig(const Json& config) {
  const Json& v = GetSection(config, "vehicle", "");
  const Json& s = GetSection(v, "wildbridge", "vehicle");
  const std::string w = "vehicle.wildbridge";
  WildbridgeVehicleConfig c;
  c.telemetry_port = GetInt(s, "telemetry_port", c.telemetry_port, w);
  c.stick_hz = GetNumber(s, "stick_hz", c.stick_hz, w);
  c.stick.horizontal_mps = GetNumber(s, "stick_horizontal_mps", c.stick.horizontal_mps, w);
  c.stick.vertical_mps = GetNumber(s, "stick_vertical_mps", c.stick.vertical_mps, w);
  c.stick.yaw_rate_dps = GetNumber(s, "stick_yaw_rate_dps", c.stick.yaw_rate_dps, w);
  c.stick.limit = GetNumber(s, "stick_limit", c.stick.limit, w);
  c.setpoint_timeout_s = GetNumber(s, "setpoint_timeout_s", c.setpoint_timeout_s, w);
  c.link_timeout_s = GetNumber(GetSection(config, "safety", ""), "heartbeat_timeout_s",
                               c.link_timeout_s, "safety");
  c.http_timeout_s = GetNumber(s, "http_timeout_s", c.http_timeout_s, w);
  c.connect_timeout_s = GetNumber(s, "connect_timeout_s", c.connect_timeout_s, w);
  c.takeoff_timeout_s = GetNumber(s, "takeoff_timeout_s", c.takeoff_timeout_s, w);
  c.command_timeout_s = GetNumber(s, "command_timeout_s", c.command_timeout_s, w);
  c.takeoff_done_alt_m = GetNumber(s, "takeoff_done_alt_m", c.takeoff_done_alt_m, w);
  const int max_line = GetInt(s, "max_line_bytes", static_cast<int>(c.max_line_bytes), w);
  c.safety_token = GetString(s, "safety_token", c.safety_token, w);
  const std::string action =
      GetString(s, "guardian_action", wb::SafeActionName(c.guardian_action), w);
  c.discovery_port = GetInt(s, "discovery_port", c.discovery_port, w);
  c.discovery_target = GetString(s, "discovery_target", c.discovery_target, w);
  c.discovery_timeout_s = GetNumber(s, "discovery_timeout_s", c.discovery_timeout_s, w);
  c.gimbal_pitch_deg = GetNumber(v, "gimbal_pitch_deg", c.gimbal_pitch_deg, "vehicle");
  if (c.telemetry_port < 0 || c.telemetry_port > 65535) {
    throw Error(w + ".telemetry_port: must be 0..65535");
  }
  if (c.discovery_port < 1 || c.discovery_port > 65535) {
    throw Error(w + ".discovery_port: must be 1..65535");
  }
  if (!(c.stick_hz >= 5 && c.stick_hz <= 50)) throw Error(w + ".stick_hz: must be 5..50");
  if (!(c.stick.horizontal_mps > 0) || !(c.stick.vertical_mps > 0) || !(c.stick.yaw_rate_dps > 0)) {
    throw Error(w + ": stick_*_mps and stick_yaw_rate_dps must be > 0");
  }
  if (!(c.stick.limit > 0 && c.stick.limit <= 1)) throw Error(w + ".stick_limit: must be (0, 1]");
  if (!(c.setpoint_timeout_s > 0) || !(c.link_timeout_s > 0) || !(c.http_timeout_s > 0) ||
      !(c.connect_timeout_s > 0) || !(c.takeoff_timeout_s > 0) || !(c.command_timeout_s > 0) ||
      !(c.discovery_timeout_s > 0)) {
    throw Error(w + ": timeouts must be > 0");
  }
  if (!(c.takeoff_done_alt_m > 0)) throw Error(w + ".takeoff_done_alt_m: must be > 0");
  if (max_line < 1024) throw Error(w + ".max_line_bytes: must be >= 1024");
  c.max_line_bytes = static_cast<size_t>(max_line);
  if (!wb::ParseSafeAction(action, &c.guardian_action)) {
    throw Error(w + ".guardian_action: \"" + action + "\" is not hover or return");
  }
  for (char ch : c.safety_token) {
    if (static_cast<unsigned char>(ch) < 0x21 || static_cast<unsigned char>(ch) > 0x7e) {
      throw Error(w + ".safety_token: only printable ASCII without spaces");
    }
  }
  if (!(c.gimbal_pitch_deg >= -90 && c.gimbal_pitch_deg <= 0)) {
    throw Error("vehicle.gimbal_pitch_deg: must be in [-90, 0]");
  }
  return c;
}

wb::Address ResolveWildbridgeUrl(const std::string& url, const WildbridgeVehicleConfig& cfg) {
  const std::string what = "--vehicle " + url;
  const std::string prefix = "wildbridge:";
  if (url.rfind(prefix, 0) != 0 || url.size() == prefix.size()) {
    throw Error(what + ": expected wildbridge:HOST[:PORT] or wildbridge:auto");
  }
  const std::string rest = url.substr(prefix.size());
  if (rest == "auto") {
    const wb::DiscoveryReply r =
        wb::Discover(cfg.discovery_target, cfg.discovery_port, cfg.discovery_timeout_s);
    return {r.ip, wb::kHttpPort};
  }
  const wb::Address a = wb::ParseAddress(rest, wb::kHttpPort, what);
  if (a.port == 0) throw Error(what + ": port 0");
  return a;
}

std::unique_ptr<Vehicle> OpenWildbridgeVehicle(const std::string& url, const Json& config) {
  const WildbridgeVehicleConfig cfg = WildbridgeVehicleFromConfig(config);
  const wb::Address a = ResolveWildbridgeUrl(url, cfg);
  return std::make_unique<WildbridgeVehicle>(a.host, a.port, cfg);
}

WildbridgeVehicle::WildbridgeVehicle(const std::string& host, int http_port,
                                     const WildbridgeVehicleConfig& cfg,
                                     std::function<double()> clock)
    : cfg_(cfg), clock_(clock ? std::move(clock) : std::function<double()>(MonotonicSeconds)) {
  wb::ClientConfig cc;
  cc.host = host;
  cc.http_port = http_port;
  cc.timeout_s = cfg_.http_timeout_s;
  cc.safety_token = cfg_.safety_token;
  client_ = std::make_unique<wb::Client>(cc);
  info_ = client_->Probe();  // throws for a host that is not WildBridge
  wb::TelemetryLinkConfig tc;
  tc.host = host;
  tc.port = cfg_.telemetry_port > 0 ? cfg_.telemetry_port : info_.telemetry_port;
  tc.max_line_bytes = cfg_.max_line_bytes;
  tc.connect_timeout_s = std::min(1.0, cfg_.connect_timeout_s);
  tel_ = std::make_unique<wb::TelemetryLink>(tc, clock_, [this] { cv_.notify_all(); });
  t0_ = clock_();
  tx_ = std::thread([this] { TxLoop(); });
}

WildbridgeVehicle::~WildbridgeVehicle() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    cmd_ = ::doac::Command{};
    streaming_ = false;
    stopped_ = true;
  }
  stop_ = true;
  cv_.notify_all();
  if (tx_.joinable()) tx_.join();
  SendStick(wb::Sticks{});  // the app keeps the last stick for ever: leave it at zero
  tel_.reset();
}

bool WildbridgeVehicle::Fresh(const wb::TelemetrySample& s) const {
  return s.valid && s.changed_s >= 0 && clock_() - s.changed_s <= cfg_.link_timeout_s;
}

bool WildbridgeVehicle::Landed(const wb::TelemetryRecord& r) const {
  if (r.flight_mode && *r.flight_mode == "AUTO_TAKE_OFF") return false;
  return r.alt_m && *r.alt_m < cfg_.takeoff_done_alt_m;
}

wb::Sticks WildbridgeVehicle::StickNow(double now) {
  const bool fresh = now - cmd_time_ <= cfg_.setpoint_timeout_s;
  if (!streaming_ || stopped_ || !engaged_ || rejected_ || !fresh || !Fresh(tel_->Newest())) {
    return wb::Sticks{};
  }
  bool sat = false;
  const wb::Sticks s = wb::SticksFromCommand(cmd_, cfg_.stick, &sat);
  if (sat) ++sticks_saturated_;
  return s;
}

bool WildbridgeVehicle::SendStick(const wb::Sticks& s) {
  std::lock_guard<std::mutex> tx(tx_mu_);
  const wb::CommandResult r = client_->Stick(s);
  ++sticks_sent_;
  std::lock_guard<std::mutex> lock(mu_);
  last_stick_ = s;
  last_reply_ = r.text;
  if (r.code != wb::CommandResult::kNoAnswer) last_answer_s_ = clock_();
  if (r.code == wb::CommandResult::kNoAnswer) {
    ++sticks_failed_;
  } else if (r.code == wb::CommandResult::kRejected && engaged_) {
    rejected_ = true;  // the pilot (or the safety computer) has the aircraft
  }
  return r.code != wb::CommandResult::kNoAnswer;
}

void WildbridgeVehicle::TxLoop() {
  using namespace std::chrono;
  const auto period = duration<double>(1.0 / cfg_.stick_hz);
  auto next = steady_clock::now();
  uint64_t seen = 0;
  while (!stop_) {
    wb::Sticks s;
    {
      std::lock_guard<std::mutex> lock(mu_);
      s = StickNow(clock_());
      seen = setpoints_;
    }
    if (SendStick(s) && seen > delivered_) delivered_ = seen;
    next += duration_cast<steady_clock::duration>(period);
    if (next < steady_clock::now()) next = steady_clock::now();
    std::unique_lock<std::mutex> lock(mu_);
    // A new setpoint goes out at once; otherwise the stream repeats at stick_hz.
    cv_.wait_until(lock, next, [&] { return stop_.load() || setpoints_ != seen; });
  }
}

Telemetry WildbridgeVehicle::GetTelemetry() {
  const wb::TelemetrySample s = tel_->Newest();
  Telemetry t;
  t.t = clock_() - t0_;
  t.gimbal_pitch_deg = cfg_.gimbal_pitch_deg;
  t.battery_frac = NAN;
  t.alt_abs_m = NAN;  // the app reports height above take-off only
  if (!s.valid) return t;
  const wb::TelemetryRecord& r = s.rec;
  if (r.HasPosition()) {
    t.has_gps = true;
    t.lat_deg = *r.lat_deg, t.lon_deg = *r.lon_deg;
    t.alt_rel_m = *r.alt_m;
    if (r.home_lat_deg && r.home_lon_deg) {
      GeoToLocal(*r.home_lat_deg, *r.home_lon_deg, t.lat_deg, t.lon_deg, &t.north_m, &t.east_m);
      t.down_m = -t.alt_rel_m;
      t.has_local = true;
    }
  }
  if (r.vn) t.vn = *r.vn, t.ve = *r.ve, t.vd = *r.vd;
  if (r.heading_deg) {
    double yaw = *r.heading_deg * M_PI / 180.0;
    yaw = std::fmod(yaw, 2 * M_PI);
    if (yaw < 0) yaw += 2 * M_PI;
    t.yaw_rad = yaw;
  }
  if (r.gimbal_pitch_deg) t.gimbal_pitch_deg = std::clamp(*r.gimbal_pitch_deg, -90.0, 90.0);
  if (r.battery_pct) t.battery_frac = *r.battery_pct / 100.0;
  return t;
}

VehicleStatus WildbridgeVehicle::GetStatus() {
  const wb::TelemetrySample s = tel_->Newest();
  // The first refused telemetry line (not JSON, over the cap) is said once,
  // as one line, from the control loop that polls the status.
  if (!error_said_) {
    const std::string e = tel_->last_error();
    if (!e.empty()) {
      error_said_ = true;
      std::fprintf(stderr, "wildbridge: %s\n", e.c_str());
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  VehicleStatus st;
  st.last_heartbeat_s = s.valid ? s.changed_s : -1;
  // The commands' side must answer too: a hung HTTP server is a lost link.
  if (last_answer_s_ < st.last_heartbeat_s) st.last_heartbeat_s = last_answer_s_;
  st.connected = Fresh(s) && clock_() - last_answer_s_ <= cfg_.link_timeout_s;
  st.armed = s.valid && !Landed(s.rec);
  const bool mo = s.valid && s.rec.manual_override && *s.rec.manual_override;
  const bool vs = s.valid && s.rec.flight_mode && *s.rec.flight_mode == "VIRTUAL_STICK";
  st.in_control = engaged_ && !rejected_ && !mo && vs;
  st.streaming = !stopped_;
  st.mode = s.valid && s.rec.flight_mode ? *s.rec.flight_mode : "UNKNOWN";
  if (mo) st.mode += "+MANUAL_OVERRIDE";
  return st;
}

void WildbridgeVehicle::SendVelocity(const ::doac::Command& cmd) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_) return;  // only StartOffboard streams again
    cmd_ = cmd;
    cmd_time_ = clock_();
    streaming_ = true;
    ++setpoints_;
  }
  cv_.notify_all();  // out at once; the stream repeats it at stick_hz
}

VehicleResult WildbridgeVehicle::StartOffboard() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopped_ = false;
    streaming_ = true;
    cmd_ = ::doac::Command{};
    cmd_time_ = clock_();
    ++setpoints_;
  }
  cv_.notify_all();
  return VehicleResult::Ok();
}

VehicleResult WildbridgeVehicle::StopOffboard() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopped_ = true;
    streaming_ = false;
    cmd_ = ::doac::Command{};
    ++setpoints_;
  }
  cv_.notify_all();
  SendStick(wb::Sticks{});  // explicit zero now, not at the next tick
  return VehicleResult::Ok();
}

VehicleResult WildbridgeVehicle::HoldPosition() { return StopOffboard(); }

VehicleResult WildbridgeVehicle::Dispatch(const std::string& what, const std::string& route) {
  const wb::CommandResult r = client_->Post(route);
  const std::string head = "wildbridge: " + what + ": ";
  switch (r.code) {
    case wb::CommandResult::kDispatched:
      return VehicleResult::Ok();
    case wb::CommandResult::kNoAnswer:
      return VehicleResult::Fail(VehicleResult::kNoLink, head + r.text);
    case wb::CommandResult::kNotFound:
      return VehicleResult::Fail(VehicleResult::kDenied, head + "the app (build " +
                                                             wb::AppBuildName(info_.build) +
                                                             ") does not know it: " + r.text);
    case wb::CommandResult::kRejected:
      return VehicleResult::Fail(VehicleResult::kTemporarilyRejected, head + r.text);
    default:
      return VehicleResult::Fail(VehicleResult::kDenied, head + r.text);
  }
}

bool WildbridgeVehicle::WaitTelemetry(const std::function<bool(const wb::TelemetryRecord&)>& pred,
                                      double timeout_s) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                             std::chrono::duration<double>(timeout_s));
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    lock.unlock();
    const wb::TelemetrySample s = tel_->Newest();
    const bool ok = Fresh(s) && pred(s.rec);
    lock.lock();
    if (ok) return true;
    if (stop_ || std::chrono::steady_clock::now() >= deadline) return false;
    cv_.wait_until(
        lock, std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
  }
}

VehicleResult WildbridgeVehicle::Engage() {
  if (!WaitTelemetry([](const wb::TelemetryRecord& r) { return r.HasPosition(); },
                     cfg_.connect_timeout_s)) {
    const std::string err = tel_->last_error();
    return VehicleResult::Fail(VehicleResult::kNoLink,
                               "wildbridge: no fresh telemetry with a position within " +
                                   std::to_string(cfg_.connect_timeout_s).substr(0, 4) + " s" +
                                   (err.empty() ? "" : " (" + err + ")"));
  }
  const wb::TelemetryRecord r = tel_->Newest().rec;
  if (r.manual_override && *r.manual_override) {
    return VehicleResult::Fail(VehicleResult::kDenied,
                               "wildbridge: the app's manual override is active (the pilot has "
                               "the sticks; the pilot clears it in the app)");
  }
  if (Landed(r)) {  // virtual sticks come on after the take-off (which turns them off)
    {
      std::lock_guard<std::mutex> lock(mu_);
      rejected_ = false;
    }
    return StartOffboard();
  }
  if (VehicleResult e = Dispatch("enableVirtualStick", client_->routes().enable_virtual_stick);
      !e) {
    return e;
  }
  if (!WaitTelemetry(
          [](const wb::TelemetryRecord& x) {
            return x.flight_mode && *x.flight_mode == "VIRTUAL_STICK";
          },
          cfg_.command_timeout_s)) {
    return VehicleResult::Fail(VehicleResult::kTimeout,
                               "wildbridge: enableVirtualStick dispatched but telemetry never "
                               "showed VIRTUAL_STICK");
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    engaged_ = true;
    rejected_ = false;
  }
  return StartOffboard();
}

VehicleResult WildbridgeVehicle::BeginClimb(double alt_m) {
  (void)alt_m;  // the app's take-off has no height: RunTakeoff climbs the rest with sticks
  if (!Landed(tel_->Newest().rec)) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (engaged_) return VehicleResult::Ok();
    }
    return Engage();
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    engaged_ = false;  // /send/takeoff turns virtual sticks off
  }
  SendStick(wb::Sticks{});
  if (VehicleResult r = Dispatch("takeoff", client_->routes().takeoff); !r) return r;
  const double done = cfg_.takeoff_done_alt_m;
  if (!WaitTelemetry(
          [done](const wb::TelemetryRecord& r) {
            return (r.flight_mode && *r.flight_mode == "AUTO_TAKE_OFF") ||
                   (r.alt_m && *r.alt_m >= done);
          },
          cfg_.command_timeout_s)) {
    return VehicleResult::Fail(VehicleResult::kDenied,
                               "wildbridge: takeoff dispatched but telemetry shows no take-off");
  }
  if (!WaitTelemetry(
          [done](const wb::TelemetryRecord& r) {
            return r.alt_m && *r.alt_m >= done &&
                   !(r.flight_mode && *r.flight_mode == "AUTO_TAKE_OFF");
          },
          cfg_.takeoff_timeout_s)) {
    return VehicleResult::Fail(VehicleResult::kTimeout,
                               "wildbridge: not hovering after the take-off");
  }
  return Engage();
}

VehicleResult WildbridgeVehicle::Land() {
  StopOffboard();
  if (VehicleResult r = Dispatch("land", client_->routes().land); !r) return r;
  {
    std::lock_guard<std::mutex> lock(mu_);
    engaged_ = false;
  }
  if (WaitTelemetry(
          [this](const wb::TelemetryRecord& r) {
            return (r.flight_mode && *r.flight_mode == "AUTO_LANDING") || Landed(r);
          },
          cfg_.command_timeout_s)) {
    return VehicleResult::Ok();
  }
  return VehicleResult::Fail(
      GetStatus().connected ? VehicleResult::kTimeout : VehicleResult::kNoLink,
      "wildbridge: land dispatched but telemetry never showed AUTO_LANDING");
}

VehicleResult WildbridgeVehicle::ReturnToLaunch() {
  StopOffboard();
  if (VehicleResult r = Dispatch("RTH", client_->routes().rth); !r) return r;
  {
    std::lock_guard<std::mutex> lock(mu_);
    engaged_ = false;
  }
  if (WaitTelemetry(
          [this](const wb::TelemetryRecord& r) {
            return (r.flight_mode &&
                    (*r.flight_mode == "GO_HOME" || *r.flight_mode == "AUTO_LANDING")) ||
                   Landed(r);
          },
          cfg_.command_timeout_s)) {
    return VehicleResult::Ok();
  }
  return VehicleResult::Fail(
      GetStatus().connected ? VehicleResult::kTimeout : VehicleResult::kNoLink,
      "wildbridge: RTH dispatched but telemetry never showed GO_HOME");
}

wb::Sticks WildbridgeVehicle::last_stick() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_stick_;
}

std::string WildbridgeVehicle::last_stick_reply() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_reply_;
}

}  // namespace doac
