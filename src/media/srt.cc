#include "media/srt.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/sanitize.h"

namespace doac {
namespace {

bool IsWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// The number after `key` (then optional spaces and ':' or '='), where the key
// starts a word. False when absent or not followed by a number.
bool NumberAfter(const std::string& s, const std::string& key, double* out) {
  size_t pos = 0;
  while ((pos = s.find(key, pos)) != std::string::npos) {
    const bool boundary = pos == 0 || !IsWordChar(s[pos - 1]);
    size_t i = pos + key.size();
    pos = i;
    if (!boundary || (i < s.size() && IsWordChar(s[i]))) continue;
    while (i < s.size() && (s[i] == ' ' || s[i] == ':' || s[i] == '=' || s[i] == '\t')) ++i;
    const char* begin = s.c_str() + i;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end != begin) {
      *out = v;
      return true;
    }
  }
  return false;
}

// "GPS(lon,lat,alt)" or "GPS (lon, lat, alt)": up to three numbers.
int GpsTriple(const std::string& s, double v[3]) {
  size_t pos = 0;
  while ((pos = s.find("GPS", pos)) != std::string::npos) {
    size_t i = pos + 3;
    pos = i;
    while (i < s.size() && s[i] == ' ') ++i;
    if (i >= s.size() || s[i] != '(') continue;
    ++i;
    int n = 0;
    while (n < 3) {
      while (i < s.size() && (s[i] == ' ' || s[i] == ',')) ++i;
      const char* begin = s.c_str() + i;
      char* end = nullptr;
      const double x = std::strtod(begin, &end);
      if (end == begin) break;
      v[n++] = x;
      i += static_cast<size_t>(end - begin);
    }
    if (n >= 2) return n;
  }
  return 0;
}

// Spark / Mavic Air "..., H 30m, ...": height above take-off.
bool HeightToken(const std::string& s, double* out) {
  for (size_t pos = s.find("H "); pos != std::string::npos; pos = s.find("H ", pos + 1)) {
    if (pos > 0 && s[pos - 1] != ' ' && s[pos - 1] != ',') continue;
    const char* begin = s.c_str() + pos + 2;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end != begin && *end == 'm') {
      *out = v;
      return true;
    }
  }
  return false;
}

// "2023-01-05 10:12:33.123" or "2017.08.05 14:11:51" -> "2023-01-05T10:12:33.123".
bool DateTime(const std::string& s, std::string* iso) {
  for (size_t i = 0; i + 19 <= s.size(); ++i) {
    auto d = [&](size_t k) { return std::isdigit(static_cast<unsigned char>(s[i + k])) != 0; };
    if (!(d(0) && d(1) && d(2) && d(3) && (s[i + 4] == '-' || s[i + 4] == '.') && d(5) && d(6) &&
          s[i + 7] == s[i + 4] && d(8) && d(9) && (s[i + 10] == ' ' || s[i + 10] == 'T') && d(11) &&
          d(12) && s[i + 13] == ':' && d(14) && d(15) && s[i + 16] == ':' && d(17) && d(18))) {
      continue;
    }
    std::string out = s.substr(i, 4) + "-" + s.substr(i + 5, 2) + "-" + s.substr(i + 8, 2) + "T" +
                      s.substr(i + 11, 8);
    size_t j = i + 19;
    if (j < s.size() && (s[j] == '.' || s[j] == ',')) {
      size_t k = j + 1;
      while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
      if (k > j + 1) out += "." + s.substr(j + 1, k - j - 1);
    }
    *iso = out;
    return true;
  }
  return false;
}

// UTF-16 text (after its byte-order mark at `start`) as UTF-8.
std::string Utf16ToUtf8(const std::string& text, size_t start, bool big_endian) {
  std::string out;
  out.reserve(text.size() / 2);
  auto unit = [&](size_t i) {
    const unsigned a = static_cast<unsigned char>(text[i]),
                   b = static_cast<unsigned char>(text[i + 1]);
    return big_endian ? (a << 8) | b : (b << 8) | a;
  };
  for (size_t i = start; i + 1 < text.size(); i += 2) {
    unsigned cp = unit(i);
    if (cp >= 0xD800 && cp < 0xDC00 && i + 3 < text.size()) {
      const unsigned lo = unit(i + 2);
      if (lo >= 0xDC00 && lo < 0xE000) {
        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        i += 2;
      }
    }
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }
  return out;
}

// The longest video an SRT time may point into (hours).
constexpr int64_t kMaxSrtHours = 999;

// "HH:MM:SS,mmm" (or '.'), spaces around it allowed: unsigned digits only, so
// "-5:00:00,000" and "99999999999:00:00,000" are refused (they were read as
// -18000 s and, overflowing, 4.4e12 s). Hours 0..kMaxSrtHours, minutes and
// seconds 0..59, 1 to 3 digits of milliseconds.
bool ParseTimestamp(const std::string& s, double* t) {
  size_t i = 0;
  auto skip_spaces = [&] {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  };
  // Up to `max_digits` digits (at least one) as a number.
  auto digits = [&](size_t max_digits, int64_t* v) {
    const size_t start = i;
    *v = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])) &&
           i - start < max_digits) {
      *v = *v * 10 + (s[i] - '0');
      ++i;
    }
    return i > start && !(i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])));
  };
  int64_t h, m, sec, ms;
  skip_spaces();
  if (!digits(3, &h) || h > kMaxSrtHours || i >= s.size() || s[i++] != ':') return false;
  if (!digits(2, &m) || m > 59 || i >= s.size() || s[i++] != ':') return false;
  if (!digits(2, &sec) || sec > 59 || i >= s.size() || (s[i] != ',' && s[i] != '.')) return false;
  ++i;
  const size_t ms_start = i;
  if (!digits(3, &ms)) return false;
  for (size_t k = i - ms_start; k < 3; ++k) ms *= 10;  // "00:00:01,5" is 1.5 s
  skip_spaces();
  if (i != s.size()) return false;
  *t = static_cast<double>(h) * 3600.0 + static_cast<double>(m) * 60.0 + static_cast<double>(sec) +
       static_cast<double>(ms) / 1000.0;
  return true;
}

// Fills the entry from a block's text; counts the values the range checks
// leave out in `rejected` (reason -> count).
void ParseBody(const std::string& body, SrtEntry* e, std::map<std::string, int64_t>* rejected) {
  Telemetry& tel = e->telemetry;
  // A value failing the check is unknown (NaN, see Telemetry), not 0 m.
  auto altitude = [&](double v, double* out) {
    if (std::isfinite(v) && v >= -1000 && v <= 20000) {
      *out = v;
    } else {
      *out = std::nan("");
      ++(*rejected)["altitude outside [-1000, 20000] m"];
    }
  };
  double v;
  // Range-checked before the conversion (found by fuzz/srt_parse_fuzz: a
  // FrameCnt of 1e30 does not fit an int64).
  if (NumberAfter(body, "FrameCnt", &v)) {
    if (std::isfinite(v) && v >= 0 && v <= 1e12) {
      e->frame_cnt = static_cast<int64_t>(v);
    } else {
      ++(*rejected)["FrameCnt outside [0, 1e12]"];
    }
  }
  double lat = 0, lon = 0;
  bool has_lat = NumberAfter(body, "latitude", &lat);
  bool has_lon = NumberAfter(body, "longitude", &lon) || NumberAfter(body, "longtitude", &lon);
  if (!(has_lat && has_lon)) {
    double g[3];
    const int n = GpsTriple(body, g);
    if (n >= 2) {
      lon = g[0];  // DJI writes GPS(longitude, latitude, altitude)
      lat = g[1];
      has_lat = has_lon = true;
      if (n == 3) altitude(g[2], &tel.alt_abs_m);
    }
  }
  // DJI writes zeros before the first GPS fix.
  if (has_lat && has_lon && !(lat == 0 && lon == 0)) {
    if (std::abs(lat) <= 90 && std::abs(lon) <= 180) {
      tel.has_gps = true;
      tel.lat_deg = lat;
      tel.lon_deg = lon;
    } else {
      ++(*rejected)["position outside latitude +-90 / longitude +-180"];
    }
  }
  if (NumberAfter(body, "rel_alt", &v) || NumberAfter(body, "BAROMETER", &v) ||
      HeightToken(body, &v) || NumberAfter(body, "altitude", &v)) {
    altitude(v, &tel.alt_rel_m);
  }
  if (NumberAfter(body, "abs_alt", &v)) altitude(v, &tel.alt_abs_m);
  std::string iso;
  if (DateTime(body, &iso)) {
    if (IsCalendarTime(iso)) {
      tel.utc = iso;
    } else {
      ++(*rejected)["date not a calendar time"];
    }
  }
}

}  // namespace

SrtTrack SrtTrack::Parse(const std::string& raw, const std::string& origin) {
  SrtTrack track;
  std::string utf8;
  const std::string* src = &raw;
  if (raw.compare(0, 2, "\xFF\xFE") == 0 || raw.compare(0, 2, "\xFE\xFF") == 0) {
    utf8 = Utf16ToUtf8(raw, 2, raw[0] == '\xFE');
    src = &utf8;
  } else if (raw.size() >= 2 && (raw[0] == '\0' || raw[1] == '\0')) {
    throw Error(origin + ": looks like UTF-16 text without a byte-order mark; save it as UTF-8");
  }
  const std::string& text = *src;
  std::vector<std::string> lines;
  {
    size_t start = 0;
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) start = 3;  // UTF-8 BOM
    while (start <= text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      std::string l = text.substr(start, end - start);
      if (!l.empty() && l.back() == '\r') l.pop_back();
      lines.push_back(std::move(l));
      start = end + 1;
    }
  }
  auto blank = [](const std::string& l) { return l.find_first_not_of(" \t") == std::string::npos; };
  size_t i = 0;
  while (i < lines.size()) {
    if (blank(lines[i])) {
      ++i;
      continue;
    }
    SrtEntry e;
    if (lines[i].find("-->") == std::string::npos) {
      char* end = nullptr;
      e.index = std::strtoll(lines[i].c_str(), &end, 10);
      if (end == lines[i].c_str()) {
        throw Error(origin + ":" + std::to_string(i + 1) + ": expected a subtitle number");
      }
      ++i;
    } else {
      e.index = static_cast<int64_t>(track.entries_.size()) + 1;
    }
    if (i >= lines.size()) break;
    const std::string& timing = lines[i];
    const size_t arrow = timing.find("-->");
    if (arrow == std::string::npos || !ParseTimestamp(timing.substr(0, arrow), &e.start_s) ||
        !ParseTimestamp(timing.substr(arrow + 3), &e.end_s)) {
      throw Error(origin + ":" + std::to_string(i + 1) + ": \"" +
                  (timing.size() > 60 ? timing.substr(0, 60) + "..." : timing) +
                  "\": expected a timing line \"HH:MM:SS,mmm --> HH:MM:SS,mmm\" (hours 0.." +
                  std::to_string(kMaxSrtHours) + ", minutes and seconds 0..59, no sign)");
    }
    ++i;
    const size_t body_line = i + 1;
    std::string body;
    while (i < lines.size() && !blank(lines[i])) {
      body += lines[i];
      body += '\n';
      ++i;
    }
    const bool none_yet = track.rejected_.empty();
    ParseBody(body, &e, &track.rejected_);
    if (none_yet && !track.rejected_.empty()) {
      track.first_rejected_line_ = static_cast<int64_t>(body_line);
    }
    e.telemetry.t = e.start_s;
    track.entries_.push_back(std::move(e));
  }
  std::stable_sort(track.entries_.begin(), track.entries_.end(),
                   [](const SrtEntry& a, const SrtEntry& b) { return a.start_s < b.start_s; });
  for (size_t k = 0; k < track.entries_.size(); ++k) {
    if (track.entries_[k].frame_cnt >= 0)
      track.by_frame_.emplace_back(track.entries_[k].frame_cnt, k);
  }
  std::stable_sort(track.by_frame_.begin(), track.by_frame_.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  return track;
}

SrtTrack SrtTrack::Load(const std::string& path) { return Parse(ReadFile(path), path); }

std::string SrtTrack::rejected() const {
  int64_t total = 0;
  for (const auto& [reason, n] : rejected_) total += n;
  if (total == 0) return "";
  std::string s = std::to_string(total) + " value" + (total == 1 ? "" : "s") +
                  " failing range checks left out (";
  bool first = true;
  for (const auto& [reason, n] : rejected_) {
    if (!first) s += ", ";
    first = false;
    s += std::to_string(n) + " " + reason;
  }
  return s + "); the first at line " + std::to_string(first_rejected_line_);
}

std::optional<Telemetry> SrtTrack::AtTime(double t) const {
  if (entries_.empty()) return std::nullopt;
  auto it = std::upper_bound(entries_.begin(), entries_.end(), t,
                             [](double x, const SrtEntry& e) { return x < e.start_s; });
  if (it == entries_.begin()) return std::nullopt;
  return std::prev(it)->telemetry;
}

std::optional<Telemetry> SrtTrack::AtFrame(int64_t frame_idx, double fps) const {
  if (entries_.empty()) return std::nullopt;
  if (!by_frame_.empty()) {
    // The block of this frame, else the nearest one before it.
    auto it = std::upper_bound(
        by_frame_.begin(), by_frame_.end(), frame_idx,
        [](int64_t f, const std::pair<int64_t, size_t>& e) { return f < e.first; });
    if (it == by_frame_.begin()) return std::nullopt;
    return entries_[std::prev(it)->second].telemetry;
  }
  if (fps <= 0) fps = 30;
  // The frame's midpoint: robust to millisecond rounding of block starts.
  return AtTime((static_cast<double>(frame_idx) - 0.5) / fps);
}

std::optional<std::string> FindSrtFor(const std::string& video_path) {
  namespace fs = std::filesystem;
  const fs::path p(video_path);
  fs::path stem = p;
  stem.replace_extension();
  for (const fs::path& c : {fs::path(stem.string() + ".SRT"), fs::path(stem.string() + ".srt"),
                            fs::path(video_path + ".SRT"), fs::path(video_path + ".srt")}) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return c.string();
  }
  return std::nullopt;
}

std::optional<SrtTrack> LoadSidecar(const std::string& video_path, std::string* warning) {
  const auto path = FindSrtFor(video_path);
  if (!path) {
    if (warning) *warning = video_path + ": no .SRT sidecar found; captures carry no GPS";
    return std::nullopt;
  }
  SrtTrack t = SrtTrack::Load(*path);
  if (warning) {
    const bool any_gps = std::any_of(t.entries().begin(), t.entries().end(),
                                     [](const SrtEntry& e) { return e.telemetry.has_gps; });
    std::string w;
    if (!any_gps) w = "sidecar has no GPS positions; captures carry no GPS";
    const std::string rej = t.rejected();
    if (!rej.empty()) w += (w.empty() ? "" : "; ") + rej;
    *warning = w.empty() ? "" : *path + ": " + w;
  }
  return t;
}

}  // namespace doac
