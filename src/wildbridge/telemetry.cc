#include "wildbridge/telemetry.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/config.h"

namespace doac::wildbridge {
namespace {

std::optional<double> Num(const Json& o, const char* key) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> Int(const Json& o, const char* key) {
  const auto v = Num(o, key);
  if (!v || *v != std::floor(*v) || std::abs(*v) > 1e9) return std::nullopt;
  return static_cast<int>(*v);
}

std::optional<bool> Bool(const Json& o, const char* key) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_boolean()) return std::nullopt;
  return it->get<bool>();
}

std::optional<std::string> Str(const Json& o, const char* key) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_string()) return std::nullopt;
  return it->get<std::string>();
}

const Json* Obj(const Json& o, const char* key) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_object()) return nullptr;
  return &*it;
}

std::string F(double v, int digits) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", digits, v);
  return b;
}

const char* B(bool v) { return v ? "true" : "false"; }

}  // namespace

bool ParseTelemetryLine(std::string_view line, TelemetryRecord* rec, std::string* err) {
  *rec = TelemetryRecord{};
  const Json j = Json::parse(line.begin(), line.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    *err = "not JSON";
    return false;
  }
  if (!j.is_object()) {
    *err = "not a JSON object";
    return false;
  }
  if (j.empty()) {
    rec->empty = true;
    return true;
  }
  rec->drone_name = Str(j, "droneName");
  if (const Json* s = Obj(j, "speed")) {
    const auto x = Num(*s, "x"), y = Num(*s, "y"), z = Num(*s, "z");
    if (x && y && z) rec->vn = x, rec->ve = y, rec->vd = z;
  }
  if (auto h = Num(j, "heading"); h && std::abs(*h) <= 360) rec->heading_deg = h;
  if (const Json* a = Obj(j, "attitude")) {
    rec->pitch_deg = Num(*a, "pitch");
    rec->roll_deg = Num(*a, "roll");
    rec->yaw_deg = Num(*a, "yaw");
  }
  if (const Json* l = Obj(j, "location")) {
    const auto la = Num(*l, "latitude"), lo = Num(*l, "longitude"), al = Num(*l, "altitude");
    // 0,0 is DJI's default before a fix: unknown, not a position.
    if (la && lo && al && std::abs(*la) <= 90 && std::abs(*lo) <= 180 && !(*la == 0 && *lo == 0)) {
      rec->lat_deg = la, rec->lon_deg = lo, rec->alt_m = al;
    }
  }
  if (const Json* g = Obj(j, "gimbalAttitude")) {
    if (auto p = Num(*g, "pitch"); p && std::abs(*p) <= 180) rec->gimbal_pitch_deg = p;
  }
  if (const Json* h = Obj(j, "homeLocation")) {
    const auto la = Num(*h, "latitude"), lo = Num(*h, "longitude");
    if (la && lo && std::abs(*la) <= 90 && std::abs(*lo) <= 180 && !(*la == 0 && *lo == 0)) {
      rec->home_lat_deg = la, rec->home_lon_deg = lo;
    }
  }
  rec->home_set = Bool(j, "homeSet");
  if (auto b = Int(j, "batteryLevel"); b && *b >= 0 && *b <= 100) rec->battery_pct = b;
  if (auto s = Int(j, "satelliteCount"); s && *s >= 0) rec->satellites = s;
  rec->flight_mode = Str(j, "flightMode");
  rec->manual_override = Bool(j, "isManualOverrideActive");
  rec->waypoint_reached = Bool(j, "waypointReached");
  rec->yaw_reached = Bool(j, "yawReached");
  rec->altitude_reached = Bool(j, "altitudeReached");
  return true;
}

std::string AppTelemetryLine(const AppTelemetry& t) {
  std::string s;
  s.reserve(1400);
  s += "{\"droneName\":\"" + t.drone_name + "\"";
  s += ",\"speed\":{\"x\":" + F(t.vn, 3) + ",\"y\":" + F(t.ve, 3) + ",\"z\":" + F(t.vd, 3) + "}";
  s += ",\"heading\":" + F(t.heading_deg, 2);
  s += ",\"attitude\":{\"pitch\":" + F(t.pitch_deg, 2) + ",\"roll\":" + F(t.roll_deg, 2) +
       ",\"yaw\":" + F(t.yaw_deg, 2) + "}";
  s += ",\"location\":{\"latitude\":" + F(t.lat_deg, 9) + ",\"longitude\":" + F(t.lon_deg, 9) +
       ",\"altitude\":" + F(t.alt_m, 3) + "}";
  s += ",\"phoneLocation\":{\"latitude\":0.0,\"longitude\":0.0,\"heading\":0.0,\"pressure\":0.0,"
       "\"battery\":-1,\"wifiRssi\":-100}";
  s += ",\"webRtc\":{\"status\":\"idle\",\"targetFps\":10,\"outputFps\":0,\"totalFrames\":0}";
  s += ",\"gimbalAttitude\":{\"pitch\":" + F(t.gimbal_pitch_deg, 2) +
       ",\"roll\":" + F(t.gimbal_roll_deg, 2) + ",\"yaw\":" + F(t.gimbal_yaw_deg, 2) + "}";
  s += ",\"gimbalJointAttitude\":{\"pitch\":" + F(t.gimbal_pitch_deg - t.pitch_deg, 2) +
       ",\"roll\":0.0,\"yaw\":0.0}";
  s += ",\"zoomFl\":-1,\"hybridFl\":-1,\"opticalFl\":-1";
  s += std::string(",\"zoomRatio\":") + (t.zoom_known ? "1.0" : "null");
  s += ",\"batteryLevel\":" + std::to_string(t.battery_pct);
  s += ",\"satelliteCount\":" + std::to_string(t.satellites);
  s += ",\"homeLocation\":{\"latitude\":" + F(t.home_lat_deg, 9) +
       ",\"longitude\":" + F(t.home_lon_deg, 9) + "}";
  s += ",\"distanceToHome\":" + F(t.distance_to_home_m, 2);
  s += std::string(",\"waypointReached\":") + B(t.waypoint_reached) +
       ",\"intermediaryWaypointReached\":false,\"yawReached\":" + B(t.yaw_reached) +
       ",\"altitudeReached\":" + B(t.altitude_reached);
  s += ",\"isRecording\":null";
  s += std::string(",\"homeSet\":") + B(t.home_set);
  s += ",\"remainingFlightTime\":1320,\"timeNeededToGoHome\":60,\"timeNeededToLand\":20,"
       "\"totalTime\":80,\"maxRadiusCanFlyAndGoHome\":3000.0";
  s += ",\"remainingCharge\":" + std::to_string(t.battery_pct);
  s += ",\"batteryNeededToLand\":5,\"batteryNeededToGoHome\":10,"
       "\"seriousLowBatteryThreshold\":10,\"lowBatteryThreshold\":20";
  s += ",\"flightMode\":\"" + t.flight_mode + "\"";
  if (t.with_manual_override) {
    s += std::string(",\"isManualOverrideActive\":") + B(t.manual_override) +
         ",\"autoSensingActive\":false,\"detectedTargets\":[]";
  }
  s += "}";
  return s;
}

void LineSplitter::Feed(const char* data, size_t n,
                        const std::function<void(std::string_view)>& line,
                        const std::function<void()>& overflow) {
  size_t i = 0;
  while (i < n) {
    const void* p = std::memchr(data + i, '\n', n - i);
    const size_t end = p ? static_cast<size_t>(static_cast<const char*>(p) - data) : n;
    if (skipping_) {
      if (p) skipping_ = false;
    } else {
      const size_t add = end - i;
      if (buf_.size() + add > max_line_) {
        buf_.clear();
        buf_.shrink_to_fit();
        skipping_ = !p;
        overflow();
      } else {
        buf_.append(data + i, add);
        if (p) {
          std::string_view v(buf_);
          if (!v.empty() && v.back() == '\r') v.remove_suffix(1);
          line(v);
          buf_.clear();
        }
      }
    }
    i = p ? end + 1 : n;
  }
}

}  // namespace doac::wildbridge
