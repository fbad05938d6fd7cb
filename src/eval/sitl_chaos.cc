#include "eval/sitl_chaos.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/text.h"
#include "eval/arsdk_mission.h"
#include "eval/sitl.h"
#include "run/mission_loop.h"
#include "run/sim_source.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

// The camera as the mission sees it under chaos: a stalled stream delivers
// no frame; a corrupt frame fails to decode (the supervisor hears a video
// error, as from the live capture thread) and is dropped. Either way the
// world moves on.
class ChaosSource : public FrameSource {
 public:
  ChaosSource(SimCameraSource* inner, const ChaosInjector* chaos, FailsafeSupervisor* supervisor)
      : inner_(inner), chaos_(chaos), supervisor_(supervisor), last_frame_s_(inner->Now()) {}

  bool Next(std::optional<Observation>* obs) override {
    if (!inner_->Next(obs)) return false;
    if (chaos_->video_stalled()) {
      obs->reset();
      return true;
    }
    if (chaos_->frame_corrupt()) {
      if (*obs) {
        supervisor_->Report(
            FailsafeCondition::kVideoError,
            "frame " + std::to_string((*obs)->frame.frame_idx) + ": corrupt (chaos), not decoded");
      }
      obs->reset();
      return true;
    }
    last_frame_s_ = inner_->Now();
    return true;
  }
  double Now() override { return inner_->Now(); }
  cv::Mat ImageOf(int64_t frame_idx) override { return inner_->ImageOf(frame_idx); }
  std::vector<std::string> ClassNames() const override { return inner_->ClassNames(); }
  std::string EndReason() const override { return inner_->EndReason(); }
  double LastFrameS() override { return last_frame_s_; }

 private:
  SimCameraSource* inner_;
  const ChaosInjector* chaos_;
  FailsafeSupervisor* supervisor_;
  double last_frame_s_;
};

// Every capture the mission handed to its writer, with its time, and the
// writer's progress: captures are written one at a time, in order, so the
// oldest one not yet on disk is the one being written (or next).
struct CaptureLog : MissionObserver {
  struct Entry {
    double t, wall;  // world time, monotonic clock
    std::string json;
  };
  SimCameraSource* camera = nullptr;
  ChaosInjector* chaos = nullptr;
  std::vector<Entry> entries;
  std::deque<size_t> pending;      // into entries: queued, not yet on disk
  double last_done_t = -1e9;       // world time the newest write was seen done
  double last_done_wall = -1e9;    // and the monotonic clock then
  size_t at_risk_from = SIZE_MAX;  // entries from here were unwritten when the disk filled

  void OnCapture(const MissionCapture& c) override {
    const double t = camera->world().t();
    chaos->OnCapture(t);
    entries.push_back({t, MonotonicSeconds(), c.files.json});
    if (!c.files.json.empty()) pending.push_back(entries.size() - 1);
  }
  void OnFrame(const FrameEvent&) override {
    const double now = camera->world().t();
    while (!pending.empty() && fs::exists(entries[pending.front()].json)) {
      last_done_t = now;
      last_done_wall = MonotonicSeconds();
      pending.pop_front();
    }
    if (pending.empty()) {
      chaos->OnWriterFront(-1, -1);
    } else {
      const Entry& e = entries[pending.front()];
      chaos->OnWriterFront(std::max(e.t, last_done_t), std::max(e.wall, last_done_wall));
    }
  }
  void DiskFull() {
    if (at_risk_from == SIZE_MAX) at_risk_from = pending.empty() ? entries.size() : pending.front();
  }
};

// A full disk for the capture folder: it is moved aside and a plain file
// takes its name, so every write under it fails (ENOTDIR), even as root.
// Writes are atomic (temp + rename): a failed one leaves no record behind.
void SetDiskFull(const std::string& captures, bool full) {
  const std::string away = captures + ".away";
  std::error_code ec;
  if (full) {
    if (fs::is_directory(captures)) fs::rename(captures, away, ec);
    std::ofstream(captures) << "disk full (chaos)\n";
  } else {
    fs::remove(captures, ec);
    if (fs::is_directory(away)) fs::rename(away, captures, ec);
  }
}

struct RecordCheck {
  int capture_json = 0;         // records on disk that parse
  int torn = 0;                 // records on disk that do not
  int missing = 0;              // handed to the writer, not on disk, disk not full
  int lost_to_disk_full = 0;    // handed to the writer while or after the disk was full
  int dropped = 0;              // the writer was behind (counted by the loop)
  int stale_temps = 0;          // *.tmp left (a failed write's temp, never a record)
  int64_t events_rows = 0;      // events.csv rows
  int64_t events_bad_rows = 0;  // rows with the wrong field count, or a torn last line
  int64_t events_expected = 0;  // frames the controller stepped on
};

// A capture not on disk is lost to the full disk when it was still to be
// written as the disk filled (CaptureLog::at_risk_from); otherwise missing.
void CheckRecords(const std::string& dir, const CaptureLog& caps, const MissionResult& mr,
                  RecordCheck* rc) {
  const fs::path cdir = fs::path(dir) / "captures";
  if (fs::is_directory(cdir)) {
    for (const auto& e : fs::directory_iterator(cdir)) {
      const std::string name = e.path().filename().string();
      if (name.find(".tmp") != std::string::npos) {
        ++rc->stale_temps;
        continue;
      }
      if (e.path().extension() != ".json") continue;
      try {
        const Json rec = Json::parse(ReadFile(e.path().string()));
        if (!rec.is_object()) throw Error("not an object");
        ++rc->capture_json;
      } catch (const std::exception&) {
        ++rc->torn;
      }
    }
  }
  for (size_t i = 0; i < caps.entries.size(); ++i) {
    const CaptureLog::Entry& c = caps.entries[i];
    if (c.json.empty()) {
      ++rc->dropped;
      continue;
    }
    if (fs::exists(c.json)) continue;
    if (i >= caps.at_risk_from) {
      ++rc->lost_to_disk_full;
    } else {
      ++rc->missing;
    }
  }
  rc->events_expected += mr.frames;
  const std::string path = (fs::path(dir) / "events.csv").string();
  if (!fs::exists(path)) {
    if (mr.frames > 0) rc->events_bad_rows += mr.frames;
    return;
  }
  const std::string text = ReadFile(path);
  if (!text.empty() && text.back() != '\n') ++rc->events_bad_rows;  // a torn last line
  size_t pos = 0;
  int lines = 0;
  std::vector<std::string> fields;
  size_t columns = 0;
  bool header = true;
  while (NextCsvRecord(text, &pos, &lines, &fields)) {
    if (header) {
      columns = fields.size();
      header = false;
      continue;
    }
    if (fields.size() == 1 && fields[0].empty()) continue;
    ++rc->events_rows;
    if (fields.size() != columns) ++rc->events_bad_rows;
  }
}

}  // namespace

long ReadRssKib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

ChaosFlightResult RunSitlChaosFlight(const Json& config, const std::string& policy, uint64_t seed,
                                     const ChaosFlightOptions& o) {
  if (o.out_dir.empty()) throw Error("chaos flight: no output folder");
  if (!(o.flight_s > 0)) throw Error("chaos flight: flight time must be > 0 s");
  auto log = o.log ? o.log : [](const std::string& l) { std::fprintf(stderr, "%s\n", l.c_str()); };
  MakeDirs(o.out_dir);
  const bool arsdk = o.chaos.link == ChaosLink::kArsdk;
  const auto wall0 = std::chrono::steady_clock::now();
  ChaosInjector chaos(o.chaos);
  Json sorties = Json::array();
  Json rss = Json::array();
  RecordCheck rc;
  double flight_t = 0, next_rss = 0;
  int sortie = 0;
  while (flight_t < o.flight_s - 1.0) {
    ++sortie;
    char name[32];
    std::snprintf(name, sizeof name, "sortie_%02d", sortie);
    const std::string dir = (fs::path(o.out_dir) / name).string();
    fs::remove_all(dir);
    MakeDirs(dir);
    Json cfg = config;
    cfg["sim"]["duration_s"] = o.flight_s - flight_t;
    const std::string captures = (fs::path(dir) / "captures").string();

    LineWriter fslog((fs::path(dir) / "failsafe.log").string());
    std::unique_ptr<FailsafeSupervisor> sup;
    CaptureLog caps;
    caps.chaos = &chaos;
    SimEpisodeSpec spec{cfg, policy, seed + static_cast<uint64_t>(sortie - 1), dir};
    spec.customize = [&](SimCameraSource* camera, MissionLoopOptions* lo) {
      sup = std::make_unique<FailsafeSupervisor>(FailsafeFromSafety(lo->command_path.safety),
                                                 [&](const FailsafeEvent& e) {
                                                   chaos.OnFailsafe(e);
                                                   fslog.WriteLine(e.ToLine());
                                                 });
      caps.camera = camera;
      lo->supervisor = sup.get();
      lo->reengage = chaos.reengage_flag();
      lo->stop = chaos.stop_flag();
      // As in flight: captures written off the loop (a failing disk is the
      // supervisor's sink_error), and a throw holds instead of unwinding.
      lo->async_captures = true;
      lo->hold_on_error = true;
      lo->observers.push_back(&caps);
      lo->log = [&](const std::string& l) { fslog.WriteLine("log " + l); };
    };
    spec.wrap_source = [&](SimCameraSource* camera) -> std::unique_ptr<FrameSource> {
      return std::make_unique<ChaosSource>(camera, &chaos, sup.get());
    };
    std::unique_ptr<ChaosTarget> drone;  // this sortie's, from its first step
    double world_t0 = 0;
    // Before each world step, whatever the link: the injector acts, memory
    // is sampled.
    auto before_step = [&](auto* sim_drone, double world_t) {
      if (!drone) {
        drone = ChaosTargetOf(sim_drone);
        world_t0 = world_t;
        chaos.BeginSortie(drone.get(), flight_t - world_t0, [&, captures](bool full) {
          if (full) caps.DiskFull();
          SetDiskFull(captures, full);
        });
      }
      chaos.Tick(world_t);
      const double ft = flight_t + (world_t - world_t0);
      if (ft >= next_rss) {
        rss.push_back({std::round(ft), ReadRssKib()});
        next_rss += o.rss_every_s;
      }
    };
    SimEpisodeResult r;
    try {
      if (arsdk) {
        ArsdkMissionOptions ao;
        ao.skycontroller = true;  // so that a pilot can take over
        ao.before_step = [&](SimAnafi* d, double t) { before_step(d, t); };
        r = RunArsdkMission(spec, ao);
      } else {
        SitlOptions so;
        so.autopilot = o.autopilot;
        so.before_step = [&](SimAutopilot* ap, double t) { before_step(ap, t); };
        r = RunSitlMission(spec, so);
      }
    } catch (...) {
      chaos.EndSortie();
      SetDiskFull(captures, false);
      throw;
    }
    chaos.EndSortie();
    SetDiskFull(captures, false);  // a fault still on at the end
    fslog.Close();
    CheckRecords(dir, caps, r.mission, &rc);
    const double flown = r.metrics.sim_seconds;
    flight_t += flown;
    sorties.push_back({{"sortie", sortie},
                       {"seed", spec.seed},
                       {"flight_s", std::round(flown * 10) / 10},
                       {"end_reason", r.mission.end_reason},
                       {"failsafe", r.mission.failsafe},
                       {"error", r.mission.error},
                       {"captures", static_cast<int>(caps.entries.size())},
                       {"frames", r.mission.frames}});
    log("chaos: sortie " + std::to_string(sortie) + " flew " + FormatNumber("%.0f", flown) +
        " s (" + r.mission.end_reason + "), flight " + FormatNumber("%.0f", flight_t) + " / " +
        FormatNumber("%.0f", o.flight_s) + " s, " + std::to_string(chaos.injections().size()) +
        " faults so far, VmRSS " + std::to_string(ReadRssKib()) + " KiB");
    if (flown < 1.0)
      throw Error("chaos flight: sortie " + std::to_string(sortie) + " flew " +
                  FormatNumber("%.2f", flown) + " s (" + r.mission.end_reason + ")");
  }
  rss.push_back({std::round(flight_t), ReadRssKib()});

  // Memory: the median VmRSS of the two minutes after the baseline (the
  // first minutes fill caches and pools) against the median of the last
  // five samples; single samples spike while a capture is being drawn and
  // written.
  auto median = [](std::vector<long> v) {
    if (v.empty()) return -1L;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::vector<long> first, last;
  long max_kib = 0;
  for (const Json& x : rss) {
    const double t = x[0].get<double>();
    const long kib = x[1].get<long>();
    if (t >= o.rss_baseline_s && t < o.rss_baseline_s + 120) first.push_back(kib);
    if (t >= o.rss_baseline_s) max_kib = std::max(max_kib, kib);
  }
  for (size_t i = rss.size() >= 5 ? rss.size() - 5 : 0; i < rss.size(); ++i) {
    last.push_back(rss[i][1].get<long>());
  }
  const long base_kib = median(first), end_kib = median(last);
  const bool rss_checked = base_kib > 0 && flight_t > o.rss_baseline_s + 60;
  const double growth = base_kib > 0 ? 100.0 * (end_kib - base_kib) / base_kib : 0;
  const bool rss_ok = !rss_checked || growth < o.rss_max_growth_pct;
  const bool records_ok = rc.torn == 0 && rc.missing == 0 && rc.events_bad_rows == 0 &&
                          rc.events_rows == rc.events_expected;

  Json s = chaos.Summary();
  s["flight_s"] = std::round(flight_t);
  s["policy"] = policy;
  s["autopilot"] = arsdk ? "anafi (through a SkyController)" : o.autopilot;
  s["wall_s"] =
      std::round(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  s["sorties"] = sorties;
  s["rss"] = {{"samples_s_kib", rss},
              {"baseline_s", o.rss_baseline_s},
              {"baseline_median_kib", base_kib},
              {"end_median_kib", end_kib},
              {"max_after_baseline_kib", max_kib},
              {"growth_pct", std::round(growth * 100) / 100},
              {"checked", rss_checked},
              {"ok", rss_ok}};
  s["records"] = {{"capture_json_ok", rc.capture_json},
                  {"capture_json_torn", rc.torn},
                  {"capture_missing", rc.missing},
                  {"capture_lost_to_disk_full", rc.lost_to_disk_full},
                  {"capture_dropped_writer_behind", rc.dropped},
                  {"stale_temps", rc.stale_temps},
                  {"events_rows", rc.events_rows},
                  {"events_expected", rc.events_expected},
                  {"events_bad_rows", rc.events_bad_rows},
                  {"ok", records_ok}};
  ChaosFlightResult res;
  res.ok = chaos.AllWithinBounds() && rss_ok && records_ok;
  s["ok"] = res.ok;
  res.summary = s;
  WriteFileAtomic((fs::path(o.out_dir) / "chaos.json").string(), s.dump(2) + "\n");
  return res;
}

std::string ChaosTable(const Json& s) {
  std::ostringstream out;
  out << "| fault | injected | exercised | answered within bound | max time to action | bound | "
         "action (cause) |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [name, f] : s["faults"].items()) {
    std::string causes;
    for (const auto& c : f["causes"])
      causes += (causes.empty() ? "" : " / ") + c.get<std::string>();
    const double max_ms = f["max_ms"].get<double>();
    out << "| " << name << " | " << f["injected"].get<int>() << " | " << f["exercised"].get<int>()
        << " | " << f["within_bound"].get<int>() << " / " << f["exercised"].get<int>() << " | "
        << (max_ms < 0 ? std::string("-") : FormatNumber("%.0f ms", max_ms)) << " | "
        << FormatNumber("%.0f ms", f["bound_ms"].get<double>()) << " | "
        << f["action"].get<std::string>() << " (" << causes << ") |\n";
  }
  const Json& re = s["reengage"];
  const bool arsdk = s.value("link", "mavlink") == "arsdk";
  out << "\nlink: " << s.value("link", "mavlink") << "\n";
  out << "re-engage after takeover: " << re["back_in_control"].get<int>() << " / "
      << re["requested"].get<int>()
      << (arsdk ? " with the piloting source back (SkyController -> doac)"
                : " back in OFFBOARD / GUIDED")
      << ", max " << FormatNumber("%.0f ms", re["max_ms"].get<double>()) << " (flight clock)\n";
  const Json& m = s["rss"];
  out << "VmRSS (medians): " << m["baseline_median_kib"].get<long>() << " KiB at "
      << FormatNumber("%.0f", m["baseline_s"].get<double>()) << "-"
      << FormatNumber("%.0f", m["baseline_s"].get<double>() + 120) << " s, "
      << m["end_median_kib"].get<long>() << " KiB over the last 5 samples ("
      << FormatNumber("%+.2f %%", m["growth_pct"].get<double>())
      << (m["checked"].get<bool>() ? "" : ", not checked: flight too short")
      << "), max after baseline " << m["max_after_baseline_kib"].get<long>() << " KiB\n";
  const Json& r = s["records"];
  out << "records: " << r["capture_json_ok"].get<int>() << " capture JSON parse, "
      << r["capture_json_torn"].get<int>() << " torn, " << r["capture_missing"].get<int>()
      << " missing, " << r["capture_lost_to_disk_full"].get<int>()
      << " not written while the disk was full, " << r["stale_temps"].get<int>()
      << " temp files; events.csv " << r["events_rows"].get<int64_t>() << " / "
      << r["events_expected"].get<int64_t>() << " rows, " << r["events_bad_rows"].get<int64_t>()
      << " bad\n";
  out << "sorties: " << s["sorties"].size() << ", flight "
      << FormatNumber("%.0f", s["flight_s"].get<double>()) << " s in "
      << FormatNumber("%.0f", s["wall_s"].get<double>())
      << " s wall; unprompted actions: " << s["unprompted_actions"].size()
      << "; all within bounds: " << (s["all_within_bounds"].get<bool>() ? "yes" : "NO")
      << "; ok: " << (s["ok"].get<bool>() ? "yes" : "NO") << "\n";
  return out.str();
}

}  // namespace doac
