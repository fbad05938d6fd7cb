#include "ui/review.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "ui/mission_events.h"
#include "ui/plan.h"
#include "ui/server.h"

namespace doac::ui {

extern const char kReviewHtml[];

namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxTimelinePoints = 1500;
constexpr size_t kMaxEvents = 3000;

bool IsMissionDir(const fs::path& d) {
  std::error_code ec;
  return fs::is_regular_file(d / "events.csv", ec) || fs::is_directory(d / "captures", ec);
}

std::string Base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint8_t(in[i]) << 16;
    out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += '=';
  }
  return out;
}

std::optional<MissionState> ParseState(const std::string& name) {
  for (MissionState s : {MissionState::kSearch, MissionState::kOrient, MissionState::kApproach,
                         MissionState::kCapture, MissionState::kHold, MissionState::kDone}) {
    if (name == StateName(s)) return s;
  }
  return std::nullopt;
}

double Number(const CsvTable& t, size_t r, const std::string& col, const std::string& where,
              double def = 0) {
  const std::string& v = t.Get(r, col);
  return v.empty() ? def : ParseCsvNumber(v, where + ": " + col);
}

// A log of the run (events.csv, safety.csv, track.csv) without its torn
// rows: a row with another field count than the header, or a last row with
// no line end (the flight crashed or the disk filled mid-row). A crashed
// flight is what one most wants to review, so the page is still written;
// each torn log adds one warning naming the file and the first torn line,
// which WriteReview prints and the page shows.
CsvTable ReadRunLog(const fs::path& path, std::vector<std::string>* warnings) {
  CsvTable t = ReadCsvTable(path.string(), /*keep_long_rows=*/true);
  const int want = static_cast<int>(t.columns.size());
  CsvTable kept;
  kept.columns = t.columns;
  std::string first;
  int torn = 0;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const bool cut = t.last_row_cut && r + 1 == t.rows.size();
    if (t.row_fields[r] == want && !cut) {
      kept.rows.push_back(std::move(t.rows[r]));
      kept.row_lines.push_back(t.row_lines[r]);
      kept.row_fields.push_back(want);
      continue;
    }
    if (torn++ == 0) {
      first = path.string() + ":" + std::to_string(t.row_lines[r]) + ": torn row (" +
              (cut ? "cut off before its line end"
                   : std::to_string(t.row_fields[r]) + " fields, the header has " +
                         std::to_string(want)) +
              ")";
    }
  }
  if (torn > 0) {
    warnings->push_back(first + (torn > 1 ? " and " + std::to_string(torn - 1) + " more" : "") +
                        "; left out, the page is partial");
  }
  return kept;
}

// Telemetry back from a capture record's "telemetry" object.
std::optional<Telemetry> RecordTelemetry(const Json& rec) {
  if (!rec.contains("telemetry") || !rec["telemetry"].is_object()) return std::nullopt;
  const Json& j = rec["telemetry"];
  Telemetry t;
  auto num = [&](const char* k, double def) {
    return j.contains(k) && j[k].is_number() ? j[k].get<double>() : def;
  };
  t.t = num("t", 0);
  if (j.contains("lat_deg") && j.contains("lon_deg")) {
    t.has_gps = true;
    t.lat_deg = num("lat_deg", 0);
    t.lon_deg = num("lon_deg", 0);
  }
  t.alt_abs_m = num("alt_abs_m", 0);
  t.alt_rel_m = num("alt_rel_m", 0);
  if (j.contains("ned_m") && j["ned_m"].is_array() && j["ned_m"].size() == 3 &&
      j["ned_m"][0].is_number() && j["ned_m"][1].is_number()) {
    t.has_local = true;
    t.north_m = j["ned_m"][0].get<double>();
    t.east_m = j["ned_m"][1].get<double>();
  }
  t.yaw_rad = num("yaw_rad", 0);
  return t;
}

struct Mission {
  std::string name;
  fs::path dir;
};

std::vector<Mission> FindMissions(const fs::path& run) {
  std::error_code ec;
  if (!fs::is_directory(run, ec)) throw Error(run.string() + ": no such folder");
  if (IsMissionDir(run)) return {{run.filename().string(), run}};
  std::vector<Mission> out;
  for (const auto& e : fs::directory_iterator(run, ec)) {
    if (e.is_directory() && IsMissionDir(e.path())) {
      out.push_back({e.path().filename().string(), e.path()});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Mission& a, const Mission& b) { return a.name < b.name; });
  if (out.empty()) {
    throw Error(run.string() +
                ": not a doac run folder (no events.csv or captures/, nor subfolders with them)");
  }
  return out;
}

// Throws naming `where` and the key when a field the page reads has the
// wrong type, so a damaged record is one clear line, never a crash.
void ValidateRecord(const Json& rec, const std::string& where) {
  if (!rec.is_object() || !rec.contains("frame") || !rec["frame"].is_number_integer()) {
    throw Error(where + ": not a capture record (no integer \"frame\")");
  }
  // 2^64-1 would read back as frame -1.
  if (rec["frame"].is_number_unsigned() &&
      rec["frame"].get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) {
    throw Error(where + ": \"frame\" " + rec["frame"].dump() + " is out of range (at most " +
                std::to_string(INT64_MAX) + ")");
  }
  auto want = [&](const char* key, bool ok, const char* what) {
    if (rec.contains(key) && !ok) throw Error(where + ": \"" + key + "\" is not " + what);
  };
  auto at = [&](const char* key) -> const Json& { return rec[key]; };
  want("time_s", rec.contains("time_s") && at("time_s").is_number(), "a number");
  want("conf", rec.contains("conf") && at("conf").is_number(), "a number");
  want("reason", rec.contains("reason") && at("reason").is_string(), "a string");
  want("track_id", rec.contains("track_id") && at("track_id").is_number_integer(), "an integer");
  want("pose", rec.contains("pose") && (at("pose").is_string() || at("pose").is_null()),
       "a pose name or null");
  want("files", rec.contains("files") && at("files").is_object(), "an object");
  if (rec.contains("animal") && !rec["animal"].is_null()) {
    const Json& a = rec["animal"];
    want("animal",
         a.is_object() && a.contains("lat_deg") && a["lat_deg"].is_number() &&
             a.contains("lon_deg") && a["lon_deg"].is_number(),
         "an object with numbers lat_deg and lon_deg, or null");
  }
  want("telemetry",
       rec.contains("telemetry") && (at("telemetry").is_object() || at("telemetry").is_null()),
       "an object or null");
  if (rec.contains("probabilities") && !rec["probabilities"].is_null()) {
    bool ok = rec["probabilities"].is_object();
    if (ok) {
      for (const auto& [k, v] : rec["probabilities"].items()) ok = ok && v.is_number();
    }
    want("probabilities", ok, "an object of numbers or null");
  }
}

// Reads the capture records of one mission, oldest frame first, with the
// crop embedded and the frame linked relative to `page_dir`.
std::vector<Json> ReadCaptures(const Mission& m, const fs::path& page_dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(m.dir / "captures", ec)) {
    if (e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Json> out;
  for (const fs::path& f : files) {
    Json rec;
    try {
      rec = Json::parse(ReadFile(f.string()));
    } catch (const Json::exception& e) {
      throw Error(f.string() + ": not a capture record (" + e.what() + ")");
    }
    ValidateRecord(rec, f.string());
    rec["mission"] = m.name;
    Json files_j =
        rec.contains("files") && rec["files"].is_object() ? rec["files"] : Json::object();
    Json links = Json::object();
    for (const char* key : {"crop", "frame"}) {
      if (!files_j.contains(key) || !files_j[key].is_string()) continue;
      const std::string name = files_j[key].get<std::string>();
      const fs::path img = m.dir / "captures" / fs::path(name).filename();
      if (!fs::is_regular_file(img, ec)) continue;
      if (std::string(key) == "crop") {
        links[name] = "data:image/jpeg;base64," + Base64(ReadFile(img.string()));
      } else {
        links[name] = fs::relative(fs::absolute(img), fs::absolute(page_dir), ec).generic_string();
      }
    }
    rec["links"] = links;
    out.push_back(std::move(rec));
  }
  std::sort(out.begin(), out.end(), [](const Json& a, const Json& b) {
    return a["frame"].get<int64_t>() < b["frame"].get<int64_t>();
  });
  return out;
}

// Frames per second from the captures' frame numbers and times (frames
// count from 1 at t = 0); 0 when they cannot tell.
double InferFps(const std::vector<Json>& caps) {
  for (const Json& c : caps) {
    if (c.contains("time_s") && c["time_s"].is_number() && c["time_s"].get<double>() > 0) {
      const double fps = (c["frame"].get<double>() - 1) / c["time_s"].get<double>();
      if (fps > 0) return fps;
    }
  }
  return 0;
}

Json ReadMission(const Mission& m, const fs::path& page_dir, std::vector<Json>* all_captures,
                 std::vector<std::string>* warnings) {
  Json j = Json::object();
  j["name"] = m.name;
  std::vector<Json> caps = ReadCaptures(m, page_dir);
  const double fps = InferFps(caps);
  j["fps"] = fps > 0 ? Json(fps) : Json();

  // The safety layer's flags by frame (safety.csv: a row for every command it
  // changed): failsafes, and the operator's hold ("abort"), during which the
  // controller does not step and events.csv has no rows.
  std::map<int64_t, std::string> failsafe;
  std::map<int64_t, bool> held;
  const fs::path safety = m.dir / "safety.csv";
  std::error_code ec;
  if (fs::is_regular_file(safety, ec)) {
    const CsvTable t = ReadRunLog(safety, warnings);
    for (size_t r = 0; r < t.rows.size(); ++r) {
      const std::string where = safety.string() + ":" + std::to_string(t.row_lines[r]);
      const int64_t f = static_cast<int64_t>(Number(t, r, "frame_idx", where));
      if (f <= 0) continue;
      bool hold = false;
      failsafe[f] = FailsafeFlags(t.Get(r, "flags"), &hold);
      held[f] = hold;
    }
  }

  // The states from events.csv (one row per frame the controller saw), plus
  // HOLD on the frames the operator held.
  Json states = Json::array(), cmds = Json::object(), events = Json::array();
  Json cap_frames = Json::array();
  for (const Json& c : caps) cap_frames.push_back(c["frame"]);
  std::map<std::string, int64_t> frames_in_state;
  std::map<int64_t, MissionState> state_of;
  int64_t frames = 0;
  const fs::path ev = m.dir / "events.csv";
  for (const char* k : {"frame", "forward", "lateral", "vertical", "yaw"}) cmds[k] = Json::array();
  if (fs::is_regular_file(ev, ec)) {
    const CsvTable t = ReadRunLog(ev, warnings);
    if (t.Column("frame_idx") < 0 || t.Column("state") < 0) {
      throw Error(ev.string() + ": not an events.csv (no frame_idx and state columns)");
    }
    frames = static_cast<int64_t>(t.rows.size());
    const size_t stride = std::max<size_t>(1, t.rows.size() / kMaxTimelinePoints + 1);
    for (size_t r = 0; r < t.rows.size(); ++r) {
      const std::string where = ev.string() + ":" + std::to_string(t.row_lines[r]);
      const int64_t f = static_cast<int64_t>(Number(t, r, "frame_idx", where));
      const std::string& s = t.Get(r, "state");
      const auto state = ParseState(s);
      if (!state) throw Error(where + ": unknown mission state \"" + s + "\"");
      state_of[f] = *state;
      if (r % stride == 0 || r + 1 == t.rows.size()) {
        cmds["frame"].push_back(f);
        for (const char* k : {"forward", "lateral", "vertical", "yaw"}) {
          cmds[k].push_back(Number(t, r, k, where));
        }
      }
    }
  }
  for (const auto& [f, hold] : held) {
    if (hold) state_of[f] = MissionState::kHold;
  }
  // Walk every frame in order, as the live view saw them: bands, and the
  // same events the live log and the ground station got.
  MissionEventDetector detector;
  std::map<int64_t, bool> walk;
  for (const auto& [f, s] : state_of) walk[f] = true;
  for (const auto& [f, s] : failsafe) walk[f] = true;
  std::optional<MissionState> cur;
  int64_t start = 0, last = 0;
  for (const auto& [f, unused] : walk) {
    (void)unused;
    auto st = state_of.find(f);
    if (st != state_of.end()) {
      const std::string name = StateName(st->second);
      ++frames_in_state[name];
      if (!cur || *cur != st->second) {
        if (cur) states.push_back({start, last, StateName(*cur)});
        cur = st->second;
        start = f;
      }
      last = f;
    }
    if (!cur) continue;  // nothing known yet
    LiveFrame lf;
    lf.frame_idx = f;
    lf.t = fps > 0 ? (f - 1) / fps : -1;
    lf.out.state = *cur;
    auto fs_it = failsafe.find(f);
    lf.failsafe = fs_it == failsafe.end() ? "" : fs_it->second;
    lf.hold = held.count(f) && held[f];
    for (const MissionEvent& e : detector.OnFrame(lf)) {
      if (events.size() < kMaxEvents) events.push_back(e.ToJson());
    }
  }
  if (cur) states.push_back({start, last, StateName(*cur)});
  // Capture events, in frame order among the others.
  for (const Json& c : caps) {
    CaptureRecord rec;
    rec.frame_idx = c["frame"].get<int64_t>();
    rec.t = c.value("time_s", 0.0);
    rec.reason = c.value("reason", "");
    rec.track_id =
        c.contains("track_id") && c["track_id"].is_number_integer() ? c["track_id"].get<int>() : -1;
    if (c.contains("pose") && c["pose"].is_string()) rec.pose = ParsePose(c["pose"]);
    events.push_back(detector.OnCapture(rec).ToJson());
  }
  std::stable_sort(events.begin(), events.end(), [](const Json& a, const Json& b) {
    return a["frame"].get<int64_t>() < b["frame"].get<int64_t>();
  });
  j["frames"] = frames;
  j["states"] = states;
  j["commands"] = cmds;
  j["capture_frames"] = cap_frames;
  j["events"] = events;
  j["frames_in_state"] = frames_in_state;

  // Plan: the drone's positions at the captures (the track, when the run
  // logged one in track.csv).
  PlanFrame plan_frame;
  Json track = Json::array(), pins = Json::array();
  const fs::path track_csv = m.dir / "track.csv";
  if (fs::is_regular_file(track_csv, ec)) {
    const CsvTable t = ReadRunLog(track_csv, warnings);
    for (size_t r = 0; r < t.rows.size(); ++r) {
      const std::string where = track_csv.string() + ":" + std::to_string(t.row_lines[r]);
      Telemetry tel;
      if (!t.Get(r, "north_m").empty()) {
        tel.has_local = true;
        tel.north_m = Number(t, r, "north_m", where);
        tel.east_m = Number(t, r, "east_m", where);
      } else if (!t.Get(r, "lat_deg").empty()) {
        tel.has_gps = true;
        tel.lat_deg = Number(t, r, "lat_deg", where);
        tel.lon_deg = Number(t, r, "lon_deg", where);
      }
      if (auto p = plan_frame.Locate(tel)) track.push_back({p->n, p->e});
    }
  }
  int index = 0;
  for (const Json& c : caps) {
    ++index;
    const auto tel = RecordTelemetry(c);
    if (!tel) continue;
    const auto p = plan_frame.Locate(*tel);
    if (!p) continue;
    Json pin = PlanJson(*p);
    pin["index"] = index;
    pin["track"] = c.value("track_id", -1);
    // The animal's estimated ground position, when the record has one.
    const Json& a = c.contains("animal") ? c["animal"] : Json();
    if (a.is_object() && a.contains("lat_deg") && a.contains("lon_deg")) {
      if (auto ap = plan_frame.LocateGps(a["lat_deg"], a["lon_deg"])) pin["animal"] = PlanJson(*ap);
    }
    pins.push_back(pin);
  }
  // The herd roster's individuals, where the mission wrote one.
  Json animals = Json::array();
  const fs::path roster_json = m.dir / "roster.json";
  if (fs::is_regular_file(roster_json, ec)) {
    Json roster;
    try {
      roster = Json::parse(ReadFile(roster_json.string()));
    } catch (const std::exception& e) {
      throw Error(roster_json.string() + ": not a roster (" + e.what() + ")");
    }
    animals = RosterOnPlan(roster, plan_frame);
  }
  j["plan"] = Json{{"track", track}, {"pins", pins}, {"animals", animals}, {"drone", Json()}};

  // Counts for the summary table.
  std::map<std::string, int> reasons;
  for (const Json& c : caps) ++reasons[c.value("reason", "")];
  j["captures"] = caps.size();
  j["capture_reasons"] = reasons;
  for (Json& c : caps) all_captures->push_back(std::move(c));
  return j;
}

// A JSON value safe inside <script>: '<' only ever occurs in strings, where
// \u003c means the same.
std::string ScriptSafe(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (char c : json) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

Json ReviewData(const std::string& run_dir, const std::string& page_dir) {
  const fs::path run(run_dir);
  std::vector<Json> captures;
  Json missions = Json::array();
  std::vector<std::string> warnings;
  for (const Mission& m : FindMissions(run)) {
    missions.push_back(ReadMission(m, page_dir, &captures, &warnings));
  }
  Json j = Json::object();
  j["run"] = fs::absolute(run).lexically_normal().string();
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  j["generated"] = buf;
  j["missions"] = missions;
  j["captures"] = captures;
  // Run-level tables: the replay summary and live flight's summary.
  std::error_code ec;
  const fs::path summary = run / "summary.csv";
  if (fs::is_regular_file(summary, ec)) {
    const CsvTable t = ReadCsvTable(summary.string());
    j["summary_csv"] = Json{{"columns", t.columns}, {"rows", t.rows}};
  }
  Json fly = Json::object();
  for (const Mission& m : FindMissions(run)) {
    const fs::path f = m.dir / "fly_summary.json";
    if (!fs::is_regular_file(f, ec)) continue;
    try {
      fly[m.name] = Json::parse(ReadFile(f.string()));
    } catch (const Json::exception& e) {
      throw Error(f.string() + ": not JSON (" + e.what() + ")");
    }
  }
  if (!fly.empty()) j["fly_summary"] = fly;
  j["warnings"] = warnings;
  return j;
}

std::string ReviewHtml(const Json& data) {
  std::string page = InlineAssets(kReviewHtml);
  const std::string mark = "/*DOAC_REVIEW_DATA*/null";
  const size_t at = page.find(mark);
  if (at == std::string::npos) throw Error("review page template: no data marker");
  page.replace(at, mark.size(), ScriptSafe(data.dump()));
  return page;
}

namespace {

// Every file ReviewData reads (and the folders it reads them from), so that
// --out can never name one of them, by any path (links included).
std::vector<std::string> ReviewInputs(const fs::path& run) {
  std::vector<std::string> in = {run.string(), (run / "summary.csv").string()};
  std::error_code ec;
  for (const Mission& m : FindMissions(run)) {
    in.push_back(m.dir.string());
    for (const char* f :
         {"events.csv", "safety.csv", "track.csv", "roster.json", "fly_summary.json"}) {
      in.push_back((m.dir / f).string());
    }
    in.push_back((m.dir / "captures").string());
    for (const auto& e : fs::directory_iterator(m.dir / "captures", ec)) {
      in.push_back(e.path().string());
    }
  }
  return in;
}

// True when `path` is a page this command wrote (so it may be replaced).
bool IsReviewPage(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::string head(2048, '\0');
  f.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(f.gcount()));
  return head.find("<title>doac mission review</title>") != std::string::npos;
}

// Refuses an --out that is one of the run's files: the ones the page is made
// from, and any other file inside RUN (report.md, a video, ...) that is not a
// review page written before.
void RefuseOverwritingRun(const std::string& run_dir, const std::string& out_path) {
  const fs::path run(run_dir);
  RefuseOverwritingInput(out_path, ReviewInputs(run), "--out");
  std::error_code ec, ec2;
  const fs::path out = fs::weakly_canonical(out_path, ec);
  const fs::path root = fs::weakly_canonical(run, ec2);
  if (ec || ec2 || !fs::exists(out, ec)) return;
  const auto rel = out.lexically_relative(root);
  const bool inside = !rel.empty() && *rel.begin() != "..";
  if (inside && !IsReviewPage(out)) {
    throw Error("--out " + out_path + ": is a file of the run " + run_dir +
                " and not a review page; writing there would destroy it (choose another output "
                "path, e.g. " +
                (run / "review.html").string() + ")");
  }
}

}  // namespace

void WriteReview(const std::string& run_dir, const std::string& out_path) {
  if (out_path.empty()) throw Error("--out: no output file given");
  RefuseOverwritingRun(run_dir, out_path);
  fs::path page_dir = fs::path(out_path).parent_path();
  if (page_dir.empty()) page_dir = ".";
  const Json data = ReviewData(run_dir, page_dir.string());
  WriteFileAtomic(out_path, ReviewHtml(data));
  for (const Json& w : data["warnings"]) {
    std::fprintf(stderr, "review: warning: %s\n", w.get<std::string>().c_str());
  }
}

}  // namespace doac::ui
