// WildBridge telemetry (TCP 8081, wildbridge.md §5): one JSON object per
// line, pushed about every 10 ms, most lines repeating the previous one.
//
// Parsing is strict. A line that is not a JSON object (the bare NaN or
// Infinity tokens the app's string templates can print included), `{}` (no
// aircraft yet), a `null`, a missing key, a value of the wrong type or out
// of range, and the DJI defaults that mean "not known" (location 0,0,
// battery -1, home 0,0) all leave that field unknown: never a zero.
//
//   TelemetryRecord r;
//   std::string err;
//   if (ParseTelemetryLine(line, &r, &err) && r.HasPosition()) ...
#ifndef DOAC_WILDBRIDGE_TELEMETRY_H_
#define DOAC_WILDBRIDGE_TELEMETRY_H_

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace doac::wildbridge {

// One record as doac reads it. Units as on the wire: degrees, metres, m/s.
struct TelemetryRecord {
  bool empty = false;  // the line was `{}`: the app has no aircraft
  std::optional<std::string> drone_name;
  std::optional<double> lat_deg, lon_deg, alt_m;       // location; alt above take-off
  std::optional<double> vn, ve, vd;                    // speed x, y, z: NED, m/s
  std::optional<double> heading_deg;                   // -180..180 from true north
  std::optional<double> pitch_deg, roll_deg, yaw_deg;  // attitude
  std::optional<double> gimbal_pitch_deg;              // gimbalAttitude.pitch
  std::optional<double> home_lat_deg, home_lon_deg;    // homeLocation (0,0: unset)
  std::optional<bool> home_set;
  std::optional<int> battery_pct;          // batteryLevel (-1: unknown)
  std::optional<int> satellites;           // satelliteCount (-1: unknown)
  std::optional<std::string> flight_mode;  // DJI FlightMode name; "UNKNOWN" kept
  std::optional<bool> manual_override;     // isManualOverrideActive (absent before may2026)
  std::optional<bool> waypoint_reached, yaw_reached, altitude_reached;

  bool HasPosition() const { return lat_deg && lon_deg && alt_m; }
};

// Parses one line (without its newline). False, with the reason in *err,
// when the line is not a JSON object; true otherwise, with every field that
// was not known left unset (a `{}` line sets `empty`).
bool ParseTelemetryLine(std::string_view line, TelemetryRecord* rec, std::string* err);

// What the emulator knows to print; the app's keys in the app's order
// (ACT:1828-1875). NaN prints as the bare token NaN, as the app's string
// templates do.
struct AppTelemetry {
  std::string drone_name = "drone_1";
  double vn = 0, ve = 0, vd = 0;
  double heading_deg = 0;
  double pitch_deg = 0, roll_deg = 0, yaw_deg = 0;
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
  double gimbal_pitch_deg = -90, gimbal_roll_deg = 0, gimbal_yaw_deg = 0;
  double home_lat_deg = 0, home_lon_deg = 0;
  double distance_to_home_m = 0;
  bool home_set = false;
  int battery_pct = -1;
  int satellites = -1;
  bool zoom_known = false;  // zoomRatio: null until the camera answers
  std::string flight_mode = "UNKNOWN";
  bool manual_override = false;
  bool with_manual_override = true;  // the key exists (not in jan2026)
  bool waypoint_reached = false, yaw_reached = false, altitude_reached = false;
};
std::string AppTelemetryLine(const AppTelemetry& t);

// Splits a byte stream into lines with a cap on the length of one line, so
// that a peer that never sends a newline cannot grow memory: the bytes of a
// line over `max_line` are dropped up to its newline and reported once.
class LineSplitter {
 public:
  explicit LineSplitter(size_t max_line) : max_line_(max_line) {}
  // Feeds `n` bytes: `line` for each complete line (without '\n', a '\r'
  // before it dropped), `overflow` once for each line over the cap.
  void Feed(const char* data, size_t n, const std::function<void(std::string_view)>& line,
            const std::function<void()>& overflow);
  size_t buffered() const { return buf_.size(); }
  size_t max_line() const { return max_line_; }

 private:
  size_t max_line_;
  std::string buf_;
  bool skipping_ = false;  // inside a line over the cap
};

}  // namespace doac::wildbridge

#endif  // DOAC_WILDBRIDGE_TELEMETRY_H_
