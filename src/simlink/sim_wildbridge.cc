#include "simlink/sim_wildbridge.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/angles.h"
#include "core/error.h"
#include "core/geo.h"
#include "simlink/paced_run.h"
#include "wildbridge/discovery.h"
#include "wildbridge/http.h"

namespace doac {
namespace wb = wildbridge;
namespace {

constexpr double kLoopPeriodS = 0.1;  // the app's Handler.postDelayed(…, 100)

// Kotlin's Float/Double toString for the values a client sends: "0.1", "-2.0", "1.0E-4".
std::string KotlinNumber(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char b[64];
  if (v == std::floor(v) && std::abs(v) < 1e7) {
    std::snprintf(b, sizeof(b), "%.1f", v);
  } else if (std::abs(v) >= 1e-3 && std::abs(v) < 1e7) {
    std::snprintf(b, sizeof(b), "%.7g", v);
  } else {
    std::snprintf(b, sizeof(b), "%.6E", v);
  }
  return b;
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t b = 0;
  for (;;) {
    const size_t c = s.find(sep, b);
    out.push_back(s.substr(b, c == std::string::npos ? std::string::npos : c - b));
    if (c == std::string::npos) break;
    b = c + 1;
  }
  return out;
}

// Kotlin toDouble: the whole field must be a number, or it throws.
double ToDouble(const std::string& f) {
  char* end = nullptr;
  const double v = f.empty() ? 0 : std::strtod(f.c_str(), &end);
  if (f.empty() || *end != '\0') throw Error("For input string: \"" + f + "\"");
  return v;
}

// The app's getDeviceIpAddress: wlan/ap interfaces first, else any
// non-loopback IPv4; "" when there is none.
std::string DeviceIp() {
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return "";
  std::string wlan, any;
  for (ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET || !(i->ifa_flags & IFF_UP) ||
        (i->ifa_flags & IFF_LOOPBACK)) {
      continue;
    }
    char ip[INET_ADDRSTRLEN] = {0};
    ::inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(i->ifa_addr)->sin_addr, ip, sizeof(ip));
    const std::string name = i->ifa_name ? i->ifa_name : "";
    if (wlan.empty() &&
        (name.find("wlan") != std::string::npos || name.find("ap") != std::string::npos)) {
      wlan = ip;
    }
    if (any.empty()) any = ip;
  }
  ::freeifaddrs(list);
  return wlan.empty() ? any : wlan;
}

}  // namespace

struct SimWildbridge::Loop {
  enum Kind { kWaypoint, kAltitude, kYaw } kind = kWaypoint;
  Eigen::Vector3d target{0, 0, 0};  // NED
  double yaw_deg = 0;
  double max_speed = 5;
  bool disable_on_arrival = false;  // gotoWPwithPID
  double next_tick = 0;
  double speed = 0;  // accel-limited forward speed
  Command cmd;
};

SimWildbridge::SimWildbridge(sim::World* world, const SimWildbridgeConfig& cfg)
    : world_(world), cfg_(cfg), routes_(wb::RoutesFor(cfg.build)) {
  if (!(cfg_.telemetry_period_s > 0) || cfg_.http_workers < 1) {
    throw Error("sim wildbridge: telemetry_period_s must be > 0 and http_workers >= 1");
  }
  if (cfg_.build == wb::AppBuild::kJan2026 && cfg_.telemetry_period_s == 0.01) {
    cfg_.telemetry_period_s = 0.2;  // that build's Thread.sleep(200)
  }
  http_listen_ = wb::ListenTcp(cfg_.bind_host, cfg_.http_port, 64);
  http_port_ = wb::LocalPort(http_listen_.get());
  tel_listen_ = wb::ListenTcp(cfg_.bind_host, cfg_.telemetry_port);
  telemetry_port_ = wb::LocalPort(tel_listen_.get());
  if (cfg_.discovery_port >= 0) {
    udp_ = wb::BindUdp(cfg_.bind_host, cfg_.discovery_port);
    discovery_port_ = wb::LocalPort(udp_.get());
  }
  ip_ = cfg_.advertised_ip;
  if (ip_.empty()) {
    ip_ = (!cfg_.bind_host.empty() && cfg_.bind_host != "0.0.0.0") ? cfg_.bind_host : DeviceIp();
  }
  if (!cfg_.stick_log.empty()) {
    stick_log_ = std::fopen(cfg_.stick_log.c_str(), "w");
    if (!stick_log_) throw Error(cfg_.stick_log + ": cannot write the stick log");
  }
  sim::DroneState& d = world_->mutable_drone();
  if (cfg_.start_on_ground) {
    d.pos.z() = -0.5;
    d.vel.setZero();
    state_ = State::kLanded;
  }
  home_set_ = true;  // the world's origin is the recorded home point
  aircraft_ = cfg_.aircraft_connected;
  now_ = world_->t();
  {
    std::lock_guard<std::mutex> lock(mu_);
    RebuildLine();
  }
  threads_.emplace_back([this] { AcceptHttp(); });
  for (int i = 0; i < cfg_.http_workers; ++i) threads_.emplace_back([this] { Worker(); });
  threads_.emplace_back([this] { AcceptTelemetry(); });
  threads_.emplace_back([this] { ServeTelemetry(); });
  if (udp_.valid()) threads_.emplace_back([this] { ServeDiscovery(); });
}

SimWildbridge::~SimWildbridge() {
  stop_ = true;
  q_cv_.notify_all();
  tel_cv_.notify_all();
  for (std::thread& t : threads_) t.join();
  for (int fd : queue_) ::close(fd);
  for (int fd : leaked_) ::close(fd);
  for (int fd : tel_clients_) ::close(fd);
  if (stick_log_) std::fclose(stick_log_);
}

// ---- HTTP ----

void SimWildbridge::AcceptHttp() {
  while (!stop_) {
    if (!wb::WaitReadable(http_listen_.get(), 50)) continue;
    const int c = ::accept4(http_listen_.get(), nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) continue;
    {
      std::lock_guard<std::mutex> lock(q_mu_);
      queue_.push_back(c);
    }
    q_cv_.notify_one();
  }
}

void SimWildbridge::Worker() {
  while (!stop_) {
    if (!answering_) {  // a starved or hung app: connections wait, unread
      wb::WaitReadable(-1, 20);
      continue;
    }
    int c = -1;
    {
      std::unique_lock<std::mutex> lock(q_mu_);
      q_cv_.wait_for(lock, std::chrono::milliseconds(100),
                     [this] { return stop_ || !queue_.empty(); });
      if (stop_ || queue_.empty()) continue;
      c = queue_.front();
      queue_.pop_front();
    }
    wb::AppRequest req;
    const wb::AppRead r = wb::ReadAppRequest(c, stop_, &req);
    if (r == wb::AppRead::kNoReply) {  // ACT:1924-1926: return, socket left open
      std::lock_guard<std::mutex> lock(q_mu_);
      leaked_.push_back(c);
      continue;
    }
    if (r == wb::AppRead::kClosed) {
      ::close(c);
      continue;
    }
    ++requests_;
    if (!stop_) {
      const std::string body = Handle(req.method, req.uri, req.body, req.has_token, req.token);
      wb::SendAll(c, wb::AppReply(body), wb::Monotonic() + 5);
    }
    ::close(c);
  }
}

std::string SimWildbridge::ConfigJson() const {
  std::string j = "{\"droneName\":\"" + cfg_.drone_name + "\",\"ipAddress\":\"" +
                  (ip_.empty() ? "unknown" : ip_) +
                  "\",\"httpPort\":" + std::to_string(http_port_) +
                  ",\"telemetryPort\":" + std::to_string(telemetry_port_);
  if (cfg_.build == wb::AppBuild::kJan2026) {
    j += ",\"webrtcPort\":8082}";
  } else {
    j += ",\"videoMode\":\"whip\"}";
  }
  return j;
}

std::string SimWildbridge::Handle(const std::string& method, const std::string& uri,
                                  const std::string& body, bool has_token,
                                  const std::string& token) {
  if (method == "POST") {
    const bool safety =
        cfg_.build == wb::AppBuild::kSafety && has_token && token == wb::kAppSafetyToken;
    if (cfg_.build == wb::AppBuild::kSafety && uri == routes_.release_safety) {
      if (!safety) return wb::text::kReleaseRejected;
      std::lock_guard<std::mutex> lock(mu_);
      safety_authority_ = false;
      return wb::text::kReleased;
    }
    if (cfg_.build == wb::AppBuild::kSafety && uri.rfind("/send/", 0) == 0) {
      std::lock_guard<std::mutex> lock(mu_);
      if (safety && !safety_authority_) {
        // ControlAuthority: SAFETY latches for good; onSafetyTakeover.
        safety_authority_ = true;
        loop_.reset();
        sticks_latched_ = {};
      } else if (!safety && safety_authority_) {
        return wb::text::kSafetyRejected;
      }
    }
    try {
      return HandlePost(uri, body, safety);
    } catch (const std::exception& e) {
      return std::string("Error processing request: ") + e.what();  // ACT:2186-2189
    }
  }
  if (method == "GET") return uri == "/config" ? ConfigJson() : wb::text::kGetHelp;
  if (method == "OPTIONS") return "OK";
  return "Method Not Allowed";
}

std::string SimWildbridge::HandlePost(const std::string& uri, const std::string& body, bool) {
  const bool gated = cfg_.build != wb::AppBuild::kJan2026;
  std::lock_guard<std::mutex> lock(mu_);
  auto mo_rejects = [&] { return gated && manual_override_; };
  auto cancel_loop = [&] {
    if (loop_) sticks_latched_ = {};
    loop_.reset();
  };
  if (uri == routes_.takeoff) {
    cancel_loop();
    vs_enabled_ = false;
    if (state_ == State::kLanded) state_ = State::kTakingOff;
    return wb::text::kTakeoff;
  }
  if (uri == routes_.land) {
    if (Airborne()) state_ = State::kLanding;
    return wb::text::kLand;
  }
  if (uri == routes_.rth) {
    cancel_loop();
    vs_enabled_ = false;
    if (Airborne()) {
      state_ = State::kGoHome;
      app_rth_ = true;
    }
    return wb::text::kRth;
  }
  if (uri == "/send/setRTHAltitude") {
    char* end = nullptr;
    const long v = body.empty() ? 0 : std::strtol(body.c_str(), &end, 10);
    if (body.empty() || *end != '\0') return "Invalid altitude value";
    cfg_.rth_alt_m = static_cast<double>(v);
    return "RTH altitude set to " + std::to_string(v) + " m";
  }
  if (uri == routes_.abort_mission || uri == routes_.abort_all) {
    cancel_loop();
    sticks_latched_ = {};
    LogStick(sticks_latched_);
    vs_enabled_ = false;
    return uri == routes_.abort_all ? "Received: abortAll" : "Received: abortMission";
  }
  if (uri == routes_.enable_virtual_stick) {
    if (mo_rejects()) return wb::text::kManualOverrideRejected;
    cancel_loop();
    sticks_latched_ = {};
    vs_enabled_ = true;
    return "Received: enableVirtualStick";
  }
  if (gated && uri == routes_.deactivate_manual_override) {
    manual_override_ = false;
    return wb::text::kDeactivated;
  }
  if (uri == routes_.stick) {
    if (mo_rejects()) return wb::text::kManualOverrideRejected;
    wb::Sticks s;
    std::string err;
    if (!wb::ParseStickBody(body, &s, &err)) throw Error(err);
    sticks_latched_ = s;  // latched: no watchdog
    ++sticks_;
    LogStick(s);
    return "Received: leftX: " + KotlinNumber(static_cast<float>(s.left_x)) +
           ", leftY: " + KotlinNumber(static_cast<float>(s.left_y)) +
           ", rightX: " + KotlinNumber(static_cast<float>(s.right_x)) +
           ", rightY: " + KotlinNumber(static_cast<float>(s.right_y));
  }
  if (uri == "/send/gimbal/pitch" || uri == "/send/gimbal/yaw") {
    const std::vector<std::string> f = Split(body, ',');
    if (f.size() < 3) throw Error("Index 1 out of bounds for length 1");
    const double r = ToDouble(f[0]), p = ToDouble(f[1]), y = ToDouble(f[2]);
    if (uri == "/send/gimbal/pitch" && std::isfinite(p)) {
      world_->mutable_drone().gimbal_pitch_deg = std::clamp(p, -90.0, 30.0);
    }
    return "Received: roll: " + KotlinNumber(r) + ", pitch: " + KotlinNumber(p) +
           ", yaw: " + KotlinNumber(y);
  }
  if (uri == "/send/camera/zoom") return "Received: zoom: " + KotlinNumber(ToDouble(body));
  if (uri == "/send/camera/startRecording") return "Received: camera start recording";
  if (uri == "/send/camera/stopRecording") return "Received: camera stop recording";
  const bool safety_build = cfg_.build == wb::AppBuild::kSafety;
  const sim::GeoOrigin& o = world_->config().origin;
  auto to_ned = [&](double lat, double lon, double alt) {
    double n = 0, e = 0;
    GeoToLocal(o.lat_deg, o.lon_deg, lat, lon, &n, &e);
    return Eigen::Vector3d(n, e, -alt);
  };
  if (!safety_build && uri == "/send/gotoWP") {
    if (mo_rejects()) return wb::text::kManualOverrideRejected;
    const std::vector<std::string> f = Split(body, ',');
    if (f.size() < 3) return "Invalid input. Expected format: lat,lon,alt";
    const double lat = ToDouble(f[0]), lon = ToDouble(f[1]), alt = ToDouble(f[2]);
    loop_ = std::make_unique<Loop>();
    loop_->target = to_ned(lat, lon, alt);
    loop_->max_speed = 15;  // M3E profile
    loop_->next_tick = world_->t();
    waypoint_reached_ = false;
    vs_enabled_ = true;
    return "Waypoint command received: Latitude=" + KotlinNumber(lat) +
           ", Longitude=" + KotlinNumber(lon) + ", Altitude=" + KotlinNumber(alt);
  }
  if (uri == routes_.goto_waypoint || (safety_build && uri == "/send/gotoWaypointNoseForward")) {
    if (mo_rejects()) return wb::text::kManualOverrideRejected;
    const std::vector<std::string> f = Split(body, ',');
    if (f.size() < 5) return "Invalid input. Expected format: lat,lon,alt,yaw,maxSpeed";
    const double lat = ToDouble(f[0]), lon = ToDouble(f[1]), alt = ToDouble(f[2]),
                 yaw = ToDouble(f[3]), speed = ToDouble(f[4]);
    if (loop_ && loop_->kind == Loop::kWaypoint) {  // hot-swap: only the target changes
      loop_->target = to_ned(lat, lon, alt);
      loop_->yaw_deg = yaw;
    } else {
      loop_ = std::make_unique<Loop>();
      loop_->target = to_ned(lat, lon, alt);
      loop_->yaw_deg = yaw;
      loop_->max_speed = std::max(0.0, speed);
      loop_->disable_on_arrival = !safety_build;
      loop_->next_tick = world_->t();
    }
    waypoint_reached_ = false;
    vs_enabled_ = true;
    static std::atomic<int> seq{0};
    if (safety_build) return "WAYPOINT_ACCEPTED seq=" + std::to_string(++seq);
    return "Waypoint command received: Latitude=" + KotlinNumber(lat) +
           ", Longitude=" + KotlinNumber(lon) + ", Altitude=" + KotlinNumber(alt) +
           ", Yaw=" + KotlinNumber(yaw) + ", MaxSpeed=" + KotlinNumber(speed);
  }
  if (uri == "/send/gotoAltitude" || uri == "/send/gotoYaw") {
    if (mo_rejects()) return wb::text::kManualOverrideRejected;
    const double v = ToDouble(Split(body, ',')[0]);
    loop_ = std::make_unique<Loop>();
    loop_->next_tick = world_->t();
    vs_enabled_ = true;
    if (uri == "/send/gotoAltitude") {
      loop_->kind = Loop::kAltitude;
      loop_->target.z() = -v;
      altitude_reached_ = false;
      return "Received: Altitude: " + KotlinNumber(v);
    }
    loop_->kind = Loop::kYaw;
    loop_->yaw_deg = v;
    yaw_reached_ = false;
    return "Received: yaw: " + KotlinNumber(v);
  }
  if (!safety_build && uri == "/send/navigateTrajectory") {
    if (mo_rejects()) return wb::text::kManualOverrideRejected;
    size_t n = 0;
    for (const std::string& seg : Split(body, ';')) {
      const std::vector<std::string> f = Split(seg, ',');
      if (f.size() < 3) throw Error("Index 2 out of bounds for length " + std::to_string(f.size()));
      for (int i = 0; i < 3; ++i) ToDouble(f[static_cast<size_t>(i)]);
      ++n;
    }
    return "Trajectory command received. Waypoints=" + std::to_string(n);  // not flown here
  }
  if (gated && uri == routes_.manual_override) return manual_override_ ? "true" : "false";
  if (gated && uri == "/get/autoSensing/status") return "{\"active\":false,\"targetCount\":0}";
  if (gated && uri == "/get/autoSensing/targets") return "[]";
  if (gated && uri == "/send/autoSensing/start") return "AutoSensing start requested";
  if (gated && uri == "/send/autoSensing/stop") return "AutoSensing stop requested";
  return "Not Found: " + uri;  // ACT:2184
}

void SimWildbridge::LogStick(const wb::Sticks& s) {
  if (!stick_log_) return;
  std::lock_guard<std::mutex> lock(log_mu_);
  std::fprintf(stick_log_, "%.6f %.4f %.4f %.4f %.4f\n", wb::Monotonic(), s.left_x, s.left_y,
               s.right_x, s.right_y);
  std::fflush(stick_log_);
}

// ---- Telemetry ----

void SimWildbridge::AcceptTelemetry() {
  while (!stop_) {
    if (!wb::WaitReadable(tel_listen_.get(), 50)) continue;
    const int c = ::accept4(tel_listen_.get(), nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) continue;
    if (!tel_accepting_) {
      ::close(c);
      continue;
    }
    // Lines go out as written (a Java socket would hold small writes behind
    // an unacknowledged one; on loopback that is a stall of up to 40 ms).
    const int one = 1;
    ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    std::lock_guard<std::mutex> lock(tel_mu_);
    tel_clients_.push_back(c);
  }
}

void SimWildbridge::ServeTelemetry() {
  uint64_t sent_version = 0;
  while (!stop_) {
    std::vector<int> clients;
    std::string line;
    std::vector<std::string> injected;
    {
      std::unique_lock<std::mutex> lock(tel_mu_);
      tel_cv_.wait_for(lock, std::chrono::duration<double>(cfg_.telemetry_period_s), [&] {
        return stop_ || tel_drop_ || !injected_.empty() ||
               (cfg_.push_on_update && lines_built_ != sent_version);
      });
      if (tel_drop_) {
        for (int fd : tel_clients_) ::close(fd);
        tel_clients_.clear();
        tel_drop_ = false;
      }
      sent_version = lines_built_;
      clients = tel_clients_;
      line = line_ + "\n";
      injected.swap(injected_);
    }
    std::vector<int> dead;
    for (int fd : clients) {
      bool ok = true;
      for (const std::string& raw : injected) ok = ok && wb::SendAll(fd, raw, wb::Monotonic() + 5);
      ok = ok && wb::SendAll(fd, line, wb::Monotonic() + 1);
      if (!ok) dead.push_back(fd);
    }
    version_sent_ = sent_version;
    if (!clients.empty()) ++lines_sent_;
    if (!dead.empty()) {
      std::lock_guard<std::mutex> lock(tel_mu_);
      for (int fd : dead) {
        const auto it = std::find(tel_clients_.begin(), tel_clients_.end(), fd);
        if (it != tel_clients_.end()) {
          tel_clients_.erase(it);
          ::close(fd);
        }
      }
    }
  }
}

void SimWildbridge::RebuildLine() {
  if (frozen_) return;
  std::string line = "{}";
  if (aircraft_) {
    const Telemetry t = world_->GetTelemetry();
    const sim::DroneState& d = world_->drone();
    wb::AppTelemetry a;
    a.drone_name = cfg_.drone_name;
    a.vn = t.vn, a.ve = t.ve, a.vd = t.vd;
    double h = std::fmod(d.yaw / kDeg, 360.0);
    if (h > 180) h -= 360;
    if (h < -180) h += 360;
    a.heading_deg = h;
    a.yaw_deg = h;
    const double c = std::cos(d.yaw), s = std::sin(d.yaw);
    const double fwd = d.vel.x() * c + d.vel.y() * s, lat = -d.vel.x() * s + d.vel.y() * c;
    a.pitch_deg = -std::atan(0.45 * fwd / 9.80665) / kDeg;
    a.roll_deg = std::atan(0.45 * lat / 9.80665) / kDeg;
    a.lat_deg = t.lat_deg, a.lon_deg = t.lon_deg, a.alt_m = t.alt_rel_m;
    a.gimbal_pitch_deg = d.gimbal_pitch_deg;
    a.gimbal_yaw_deg = h;
    const sim::GeoOrigin& o = world_->config().origin;
    a.home_lat_deg = o.lat_deg, a.home_lon_deg = o.lon_deg;
    a.distance_to_home_m = std::hypot(d.pos.x(), d.pos.y());
    a.home_set = home_set_;
    a.battery_pct = static_cast<int>(std::lround(100 * std::clamp(d.battery, 0.0, 1.0)));
    a.satellites = 18;
    a.zoom_known = true;
    a.flight_mode = Mode();
    a.manual_override = manual_override_;
    a.with_manual_override = cfg_.build != wb::AppBuild::kJan2026;
    a.waypoint_reached = waypoint_reached_;
    a.altitude_reached = altitude_reached_;
    a.yaw_reached = yaw_reached_;
    line = wb::AppTelemetryLine(a);
  }
  bool changed = false;
  {
    std::lock_guard<std::mutex> lock(tel_mu_);
    if (line != line_) {
      line_ = std::move(line);
      ++lines_built_;
      changed = true;
    }
  }
  if (changed && cfg_.push_on_update) tel_cv_.notify_all();
}

// ---- Discovery ----

void SimWildbridge::ServeDiscovery() {
  while (!stop_) {
    std::string payload, host;
    int port = 0;
    if (!wb::ReceiveFrom(udp_.get(), 100, &payload, &host, &port)) continue;
    if (payload.size() > 1024) payload.resize(1024);               // the app's 1024-byte buffer
    if (!wb::IsDiscoverRequest(payload) || ip_.empty()) continue;  // no address: no reply
    wb::SendTo(udp_.get(), host, port, wb::FormatDiscoveryReply(ip_, cfg_.drone_name));
  }
}

// ---- The aircraft ----

bool SimWildbridge::Airborne() const { return state_ != State::kLanded; }

std::string SimWildbridge::Mode() const {
  switch (state_) {
    case State::kLanded:
      return "GPS";
    case State::kTakingOff:
      return "AUTO_TAKE_OFF";
    case State::kFlying:
      return vs_enabled_ ? "VIRTUAL_STICK" : "GPS";
    case State::kLanding:
      return "AUTO_LANDING";
    case State::kGoHome:
      return "GO_HOME";
  }
  return "UNKNOWN";
}

void SimWildbridge::Step(double dt) {
  std::lock_guard<std::mutex> lock(mu_);
  sim::DroneState& d = world_->mutable_drone();
  Command cmd;
  switch (state_) {
    case State::kLanded:
      break;
    case State::kTakingOff:
      if (d.altitude() < cfg_.takeoff_alt_m) {
        cmd.vertical = static_cast<float>(-cfg_.climb_mps);
      } else {
        state_ = State::kFlying;
      }
      break;
    case State::kFlying:
      if (manual_override_) break;  // the pilot holds the aircraft
      if (loop_) {
        Loop& l = *loop_;
        if (world_->t() + 1e-9 >= l.next_tick) {
          l.next_tick = world_->t() + kLoopPeriodS;
          const double c = std::cos(d.yaw), s = std::sin(d.yaw);
          Command k;
          bool done = false;
          if (l.kind == Loop::kWaypoint) {
            const Eigen::Vector2d err(l.target.x() - d.pos.x(), l.target.y() - d.pos.y());
            const double dist = err.norm(), verr = -(l.target.z() - d.pos.z());
            const double want = std::min(0.4 * dist, l.max_speed);
            l.speed = std::clamp(want, l.speed - 0.5 * kLoopPeriodS, l.speed + 0.5 * kLoopPeriodS);
            const Eigen::Vector2d v =
                dist > 1e-6 ? Eigen::Vector2d(err / dist * l.speed) : Eigen::Vector2d::Zero();
            k.forward = static_cast<float>(v.x() * c + v.y() * s);
            k.lateral = static_cast<float>(-v.x() * s + v.y() * c);
            k.vertical = static_cast<float>(-std::clamp(0.8 * verr, -3.0, 3.0));
            done = dist < 1.5 && std::abs(verr) < 0.5;
            if (done) waypoint_reached_ = true;
          } else if (l.kind == Loop::kAltitude) {
            const double err = -l.target.z() - d.altitude();
            k.vertical = static_cast<float>(-std::clamp(0.4 * err, -4.0, 4.0));
            done = std::abs(err) < 0.4;
            if (done) altitude_reached_ = true;
          } else {
            double e = std::fmod(l.yaw_deg - d.yaw / kDeg, 360.0);
            if (e > 180) e -= 360;
            if (e < -180) e += 360;
            k.yaw_rate = static_cast<float>(std::clamp(3.0 * e, -30.0, 30.0) * kDeg);
            done = std::abs(e) < 0.5;
            if (done) yaw_reached_ = true;
          }
          l.cmd = k;
          if (done) {
            if (l.disable_on_arrival) vs_enabled_ = false;
            loop_.reset();
            break;
          }
        }
        cmd = loop_->cmd;
      } else if (vs_enabled_) {
        cmd = wb::CommandFromSticks(sticks_latched_, cfg_.stick_scale);
      }
      break;
    case State::kLanding:
      cmd.vertical = static_cast<float>(cfg_.descent_mps);
      break;
    case State::kGoHome: {
      const double n = d.pos.x(), e = d.pos.y(), r = std::hypot(n, e);
      if (d.altitude() < cfg_.rth_alt_m - 0.5 && r > 3) {
        cmd.vertical = static_cast<float>(-cfg_.climb_mps);
      } else if (r < 1.0) {
        state_ = State::kLanding;
        app_rth_ = false;
      } else {
        const double v = std::min(cfg_.rth_speed_mps, r);
        const double vn = -n / r * v, ve = -e / r * v, c = std::cos(d.yaw), s = std::sin(d.yaw);
        cmd.forward = static_cast<float>(vn * c + ve * s);
        cmd.lateral = static_cast<float>(-vn * s + ve * c);
      }
      break;
    }
  }
  world_->Step(dt, cmd);
  if (d.altitude() <= kSimGroundAltM && state_ == State::kLanding) state_ = State::kLanded;
  if (state_ == State::kLanded) {
    d.pos.z() = -0.5;  // stays on the ground, whatever the gusts
    d.vel.setZero();
    vs_enabled_ = false;
  }
  now_ = world_->t();
  RebuildLine();
}

void SimWildbridge::Run(const std::atomic<bool>& stop, double rate_hz) {
  RunPaced(
      stop, rate_hz, [](int) {}, [this](double dt) { Step(dt); });
}

// ---- Observations and hooks ----

wb::Sticks SimWildbridge::latched() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sticks_latched_;
}

std::string SimWildbridge::flight_mode() const {
  std::lock_guard<std::mutex> lock(mu_);
  return Mode();
}

bool SimWildbridge::virtual_stick() const {
  std::lock_guard<std::mutex> lock(mu_);
  return vs_enabled_;
}

bool SimWildbridge::manual_override() const {
  std::lock_guard<std::mutex> lock(mu_);
  return manual_override_;
}

bool SimWildbridge::safety_authority() const {
  std::lock_guard<std::mutex> lock(mu_);
  return safety_authority_;
}

void SimWildbridge::set_manual_override(bool on) {
  std::lock_guard<std::mutex> lock(mu_);
  if (cfg_.build == wb::AppBuild::kJan2026) return;  // that build has no latch
  if (on && !manual_override_) {
    loop_.reset();
    vs_enabled_ = false;  // DC: cancel the loop, disable Virtual Stick
  }
  manual_override_ = on;
  RebuildLine();
}

void SimWildbridge::set_frozen(bool on) {
  std::lock_guard<std::mutex> lock(mu_);
  frozen_ = on;
}

void SimWildbridge::set_aircraft_connected(bool on) {
  std::lock_guard<std::mutex> lock(mu_);
  aircraft_ = on;
  RebuildLine();
}

void SimWildbridge::set_http_answering(bool on) { answering_ = on; }

void SimWildbridge::set_telemetry_accepting(bool on) {
  tel_accepting_ = on;
  if (!on) {
    std::lock_guard<std::mutex> lock(tel_mu_);
    tel_drop_ = true;
  }
  tel_cv_.notify_all();
}

void SimWildbridge::InjectTelemetryLine(const std::string& raw) {
  {
    std::lock_guard<std::mutex> lock(tel_mu_);
    injected_.push_back(raw);
  }
  tel_cv_.notify_all();
}

}  // namespace doac
