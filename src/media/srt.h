// DJI-style .SRT subtitle sidecars: the per-frame GPS, altitude and time a
// DJI drone writes next to each video. Understands the common variants:
//
//   Mavic 2 / Air 2S / Mini 3 (one block per frame):
//     FrameCnt: 1, DiffTime: 33ms
//     2023-01-05 10:12:33.123
//     [iso: 100] [shutter: 1/1000.0] [fnum: 2.8] [ev: 0] ...
//     [latitude: 0.608123] [longitude: 37.012345] [rel_alt: 30.000 abs_alt: 1750.2]
//   Mini / Mini 2 (note DJI's "longtitude" spelling):
//     [latitude : 0.608] [longtitude : 37.012] [altitude: 30.0]
//   Phantom 4 / Mavic Pro (one block per second):
//     HOME(37.0,0.6) 2017.08.05 14:11:51
//     GPS(37.012,0.608,1750) BAROMETER:30.0
//   Spark / Mavic Air:
//     F/2.8, SS 1000, ISO 100, EV 0, GPS (37.012, 0.608, 18), D 10m, H 30m, ...
//
// Parenthesised GPS(...) lists longitude first, as DJI writes it. Every
// entry's telemetry has has_gps, lat/lon, alt_rel_m (rel_alt, BAROMETER, H or
// altitude), alt_abs_m (abs_alt or the GPS triple's third value) where the
// variant carries them, t = subtitle start time and utc when a date is given.
//
// Values are range-checked where they are read and left out when they fail
// (the entry keeps its other values): positions outside +-90 / +-180
// degrees, altitudes that are not finite or outside [-1000, 20000] m (left
// unknown: NaN, never 0 m), dates that are not a calendar time (2023-13-45
// 99:99:00). A timing line whose times are not HH:MM:SS,mmm with hours
// 0..999, minutes and seconds 0..59 and no sign is an error naming the line. What was left out is
// counted (rejected()) and LoadSidecar reports it in its warning. Files in
// UTF-16 (with a byte-order mark, as some tools re-save them) are read too.
#ifndef DOAC_MEDIA_SRT_H_
#define DOAC_MEDIA_SRT_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"

namespace doac {

struct SrtEntry {
  int64_t index = 0;  // subtitle number
  double start_s = 0, end_s = 0;
  int64_t frame_cnt = -1;  // "FrameCnt: N" when present
  Telemetry telemetry;
};

class SrtTrack {
 public:
  // Parses SRT text; `origin` names it in errors. Blocks without a position
  // are kept (time only). Throws doac::Error "origin:line: ..." for a
  // malformed timing line; unknown text inside blocks is ignored.
  static SrtTrack Parse(const std::string& text, const std::string& origin);
  static SrtTrack Load(const std::string& path);

  const std::vector<SrtEntry>& entries() const { return entries_; }
  // The values left out by the range checks, as one line ("" when none):
  // "3 values failing range checks left out (2 altitude outside [-1000,
  // 20000] m, 1 date not a calendar time); the first at line 7".
  std::string rejected() const;
  bool empty() const { return entries_.empty(); }
  // Telemetry at video time `t`: the block whose time span holds t, else the
  // nearest block before it (nullopt before the first block).
  std::optional<Telemetry> AtTime(double t) const;
  // Telemetry of video frame `frame_idx` (from 1): by FrameCnt when the file
  // has it, else by time (frame_idx - 1) / fps.
  std::optional<Telemetry> AtFrame(int64_t frame_idx, double fps) const;

 private:
  std::vector<SrtEntry> entries_;
  std::map<std::string, int64_t> rejected_;  // reason -> count
  int64_t first_rejected_line_ = 0;
  // (FrameCnt, entry index), sorted: lookups stay O(log n) for long videos.
  std::vector<std::pair<int64_t, size_t>> by_frame_;
};

// The sidecar of `video_path`: "<stem>.SRT" or "<stem>.srt" (also
// "<video>.SRT") next to it; nullopt when there is none.
std::optional<std::string> FindSrtFor(const std::string& video_path);

// Loads the sidecar of `video_path` when there is one. When there is none,
// sets `*warning` to one line ("DJI_0042.MP4: no .SRT sidecar found; captures
// carry no GPS") and returns nullopt. A sidecar without positions, or with
// values the range checks left out, also gets one warning line.
std::optional<SrtTrack> LoadSidecar(const std::string& video_path, std::string* warning);

}  // namespace doac

#endif  // DOAC_MEDIA_SRT_H_
