#include "run/fly.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/clock.h"
#include "core/error.h"
#include "core/text.h"
#include "media/video_source.h"
#include "mission/controller.h"
#include "perception/model_error.h"
#include "run/live_source.h"
#include "run/mission_loop.h"
#include "run/reid_fields.h"
#include "simlink/sim_vehicle.h"
#include "vehicle/failsafe.h"
#include "vehicle/mavlink_vehicle.h"
#include "vehicle/takeoff.h"

namespace doac {
namespace {

// latency.csv and the live status line.
class FlightLog : public MissionObserver {
 public:
  FlightLog(const FlyOptions& o, LiveSource* src, Vehicle* v, double t0)
      : opts_(o),
        src_(src),
        vehicle_(v),
        t0_(t0),
        latency_(o.out_dir + "/latency.csv",
                 "frame_idx,arrival_s,perceived_ms,command_ms,dropped_before") {}

  void OnFrame(const FrameEvent& e) override {
    const double sent = MonotonicSeconds();
    if (const Observation* p = e.observation) {
      const double ms = 1000.0 * (sent - p->available_s);
      latency_.WriteLine(std::to_string(p->frame.frame_idx) + "," + Fixed(p->available_s - t0_, 4) +
                         "," + Fixed(1000.0 * (p->perceived_s - p->available_s), 2) + "," +
                         Fixed(ms, 2) + "," + std::to_string(p->dropped_before));
      lat_.push_back(ms);
    }
    if (const ControlOutput* out = e.output) {
      status_ = std::string(StateName(out->state)) +
                (out->has_target
                     ? " target " + Fixed(out->target_box.w(), 0) + "x" +
                           Fixed(out->target_box.h(), 0) + " conf " + Fixed(out->target_conf, 2)
                     : " no target") +
                (out->pose_smooth ? std::string(" pose ") + PoseName(*out->pose_smooth) : "");
    }
    if (opts_.status_line && e.now_s >= next_status_) {
      next_status_ = e.now_s + 0.25;
      const VehicleStatus vs = vehicle_->GetStatus();
      const std::string flags = e.sent ? e.sent->Describe() : "";
      std::fprintf(stderr, "\r\033[K%s | lat p50 %s ms | drop %lld | link %s %s%s%s",
                   status_.c_str(), Fixed(LatencyPercentile(lat_, 50), 1).c_str(),
                   static_cast<long long>(src_->frames_dropped()), vs.connected ? "ok" : "LOST",
                   vs.mode.c_str(), flags.empty() ? "" : " | ", flags.c_str());
      std::fflush(stderr);
    }
  }
  void OnEnd(const MissionResult&) override {
    if (opts_.status_line) std::fprintf(stderr, "\n");
    latency_.Close();
  }

 private:
  const FlyOptions& opts_;
  LiveSource* src_;
  Vehicle* vehicle_;
  double t0_;
  LineWriter latency_;
  std::vector<double> lat_;
  std::string status_;
  double next_status_ = 0;
};

}  // namespace

double LatencyPercentile(std::vector<double> v, double pct) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  const double pos = pct / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

Json FlySummary::ToJson() const {
  return Json{{"frames_in", frames_in},
              {"frames_dropped", frames_dropped},
              {"frames_processed", frames_processed},
              {"frames_late", frames_late},
              {"perception", perception},
              {"predict", predict},
              {"decisions", decisions},
              {"predicted_decisions", predicted_decisions},
              {"decisions_per_s", decisions_per_s},
              {"perception_age_p50_ms", perception_age_p50_ms},
              {"perception_age_p99_ms", perception_age_p99_ms},
              {"commands", commands},
              {"hover_commands", hover_commands},
              {"captures", captures},
              {"latency_p50_ms", latency_p50_ms},
              {"latency_p99_ms", latency_p99_ms},
              {"latency_max_ms", latency_max_ms},
              {"perception_p50_ms", perception_p50_ms},
              {"over_budget_frac", over_budget_frac},
              {"seconds", seconds},
              {"end_reason", end_reason},
              {"watchdogs", watchdogs},
              {"failsafe", failsafe},
              {"error", error},
              {"captures_dropped", captures_dropped},
              {"video_errors", video_errors}};
}

FlySummary RunFly(const FlyOptions& opts) {
  if (!(opts.control_hz >= 10 && opts.control_hz <= 200)) {
    throw Error("--rate: control rate must be 10..200 Hz");
  }
  // Open everything that can fail on bad input before anything flies.
  std::unique_ptr<Controller> first = MakeController(opts.profile, opts.config);
  const CommandPathConfig path = CommandPathFromConfig(opts.config);
  // --takeoff 0 (or less) is refused, not taken as "no take-off".
  if (opts.takeoff_alt_m) CheckTakeoffAltitude(*opts.takeoff_alt_m, path.safety);
  VideoSourceOptions vo;
  vo.realtime = true;  // a file plays at its own frame rate
  // Live streams: never queue stale video. A file must not run ahead while
  // the vehicle is handed over, so it is read on demand (the capture thread
  // keeps only the newest frame either way).
  vo.latest_only = ::access(opts.video.c_str(), F_OK) != 0;
  std::unique_ptr<VideoSource> video =
      opts.make_video ? opts.make_video() : OpenVideoSource(opts.video, vo);
  std::unique_ptr<Perceiver> perceiver =
      opts.make_perceiver ? opts.make_perceiver() : MakePerceiver(opts.perception);
  const SafetyLimiter limiter(path.safety);
  RegisterSimVehicle();  // --vehicle sim
  std::unique_ptr<Vehicle> vehicle =
      opts.make_vehicle ? opts.make_vehicle() : OpenVehicle(opts.vehicle_url, opts.config);
  MakeDirs(opts.out_dir);

  // One supervisor for take-off and mission; every event to failsafe.log
  // and, as one line, to stderr.
  LineWriter failsafe_log(opts.out_dir + "/failsafe.log");
  FailsafeSupervisor supervisor(FailsafeFromSafety(path.safety), [&](const FailsafeEvent& e) {
    const std::string line = e.ToLine();
    try {
      failsafe_log.WriteLine(line);
    } catch (const std::exception&) {  // a full disk must not stop the supervisor
    }
    if (e.kind == FailsafeEvent::kAction) {
      std::fprintf(stderr, "%sfailsafe: %s\n", opts.status_line ? "\r\033[K" : "", line.c_str());
    }
  });

  if (opts.takeoff_alt_m) {
    TakeoffOptions to;
    to.alt_m = *opts.takeoff_alt_m;
    to.climb_mps = MavlinkVehicleFromConfig(opts.config).takeoff_climb_mps;
    to.period_s = 1.0 / opts.control_hz;
    to.stop = opts.stop;
    to.abort = opts.abort;
    const TakeoffResult tr =
        RunTakeoff(vehicle.get(), limiter, &supervisor, RealClock::Default(), to);
    if (!tr.ok()) {
      failsafe_log.Close();
      // The summary is written whatever ended the flight, take-off included.
      FlySummary sum;
      sum.end_reason = std::string("takeoff_") + tr.EndName();
      sum.seconds = tr.seconds;
      sum.predict = opts.predict;
      if (tr.end == TakeoffResult::kFailsafe) sum.failsafe = tr.message;
      if (tr.end != TakeoffResult::kStopped) sum.error = tr.message;
      WriteFileAtomic(opts.out_dir + "/fly_summary.json", sum.ToJson().dump(2) + "\n");
      // A signal is the operator ending the flight: hovering, a clean end.
      if (tr.end == TakeoffResult::kStopped) return sum;
      throw Error("--takeoff " + Fixed(*opts.takeoff_alt_m, 1) + ": " + tr.EndName() + ": " +
                  tr.message);
    }
  }

  Vehicle* v = vehicle.get();
  LiveSourceConfig lc;
  lc.control_hz = opts.control_hz;
  lc.image_history = opts.image_history;
  lc.pipelined = opts.pipelined;
  lc.cores = opts.perception.threads;  // --threads: the cores perception shares
  lc.on_video_error = [&supervisor](const std::string& what) {
    supervisor.Report(FailsafeCondition::kVideoError, what);
  };
  LiveSource source(
      std::move(video), std::move(perceiver), [v] { return v->GetTelemetry(); }, lc);
  const double t0 = source.Now();
  FlightLog log(opts, &source, v, t0);

  // The appearance check (mission.appearance): matched on its own thread,
  // never waited for.
  AppearanceServiceConfig appearance_cfg;
  appearance_cfg.check = AppearanceConfigFromConfig(opts.config);
  std::unique_ptr<AppearanceService> appearance;
  if (appearance_cfg.check.enabled)
    appearance = std::make_unique<AppearanceService>(appearance_cfg);

  MissionLoopOptions lo;
  lo.appearance = appearance.get();
  lo.make_controller = [&]() -> std::unique_ptr<Controller> {
    if (first) return std::move(first);
    return MakeController(opts.profile, opts.config);
  };
  lo.vehicle = v;
  lo.command_path = path;
  lo.when_done = WhenDone::kStop;
  lo.out_dir = opts.out_dir;
  lo.async_captures = true;
  lo.capture.source = opts.video;
  lo.capture.config_digest = ConfigDigest(opts.config);
  lo.capture.precision = source.Precision();
  lo.capture.reid = ReidContextFromConfig(
      opts.config, "fly:" + UtcNowIso(),
      std::filesystem::path(opts.perception.detector_path).filename().string());
  lo.capture.reid.wall_clock = true;
  lo.max_seconds = opts.max_seconds;
  lo.stop = opts.stop;
  lo.abort = opts.abort;
  lo.reengage = opts.reengage;
  lo.supervisor = &supervisor;
  lo.hold_on_error = true;
  lo.predict = opts.predict;
  lo.observers.push_back(&log);
  for (MissionObserver* o : opts.observers) lo.observers.push_back(o);
  if (opts.customize) opts.customize(v, &lo);
  const MissionResult r = RunMission(&source, lo);
  source.Stop();
  failsafe_log.Close();

  FlySummary sum;
  sum.end_reason = r.end_reason;
  sum.frames_in = source.frames_in();
  sum.frames_dropped = source.frames_dropped();
  sum.frames_processed = r.frames_perceived;
  sum.frames_late = source.frames_late();
  sum.perception = source.perception_mode();
  sum.predict = opts.predict;
  sum.decisions = r.decisions;
  sum.predicted_decisions = r.predicted;
  sum.decisions_per_s = r.seconds > 0 ? static_cast<double>(r.decisions) / r.seconds : 0;
  sum.perception_age_p50_ms = LatencyPercentile(r.decision_age_ms, 50);
  sum.perception_age_p99_ms = LatencyPercentile(r.decision_age_ms, 99);
  sum.commands = r.commands;
  sum.hover_commands = r.hover_commands;
  sum.captures = static_cast<int>(r.captures.size());
  sum.latency_p50_ms = LatencyPercentile(r.latency_ms, 50);
  sum.latency_p99_ms = LatencyPercentile(r.latency_ms, 99);
  sum.latency_max_ms =
      r.latency_ms.empty() ? -1 : *std::max_element(r.latency_ms.begin(), r.latency_ms.end());
  sum.perception_p50_ms = LatencyPercentile(r.perception_ms, 50);
  if (!r.latency_ms.empty()) {
    sum.over_budget_frac =
        static_cast<double>(std::count_if(r.latency_ms.begin(), r.latency_ms.end(),
                                          [&](double ms) { return ms > opts.budget_ms; })) /
        static_cast<double>(r.latency_ms.size());
  }
  sum.seconds = r.seconds;
  SafetyResult names;
  names.flags = r.flags_seen;
  sum.watchdogs = names.Describe();
  sum.failsafe = r.failsafe;
  sum.captures_dropped = r.captures_dropped;
  sum.video_errors = source.video_errors();
  sum.error = r.error;
  std::string err = r.error.empty() ? "" : "control loop: " + r.error;
  if (const std::string perr = source.error(); !perr.empty()) {
    // A model that throws inside its forward: one line naming the file
    // (the one path every command running models takes).
    sum.end_reason = "perception_error";
    sum.error = ErrorLine(perr);
    err = "perception: " + ModelErrorLine(opts.perception, perr);
  }
  // The summary is written whatever ended the flight.
  WriteFileAtomic(opts.out_dir + "/fly_summary.json", sum.ToJson().dump(2) + "\n");
  if (!err.empty()) throw Error(err);
  return sum;
}

}  // namespace doac
