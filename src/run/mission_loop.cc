#include "run/mission_loop.h"

#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <set>

#include "core/async_sink.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text.h"
#include "run/events_log.h"
#include "vehicle/flight_guard.h"

namespace doac {
namespace {

void DefaultLog(const std::string& line) {
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  std::fprintf(stderr, "%s\n", line.c_str());
}

bool Set(const std::atomic<bool>* f) { return f && f->load(); }

// roster.json: the controller's herd roster (mission/herd_roster.h), whole.
void WriteRoster(const std::string& out_dir, const Json& roster) {
  WriteFileAtomic((std::filesystem::path(out_dir) / "roster.json").string(), roster.dump(1) + "\n");
}

// The files of one mission; none at all without out_dir.
struct Outputs {
  std::unique_ptr<EventsLog> events;
  std::unique_ptr<CaptureWriter> captures;
  std::unique_ptr<LineWriter> safety;
  // async_captures: capture files are written by this sink, which never
  // blocks the loop (a slow disk drops and counts; a failing one is the
  // supervisor's sink_error).
  std::unique_ptr<AsyncSink> sink;

  Outputs(const MissionLoopOptions& o) {
    if (o.out_dir.empty()) return;
    MakeDirs(o.out_dir);
    RemoveStaleTemps(o.out_dir);  // left by a mission that died mid-write
    const std::filesystem::path dir(o.out_dir);
    events = std::make_unique<EventsLog>((dir / "events.csv").string());
    CaptureWriterOptions wo;
    wo.dir = (dir / "captures").string();
    captures = std::make_unique<CaptureWriter>(wo);
    if (o.async_captures) {
      AsyncSinkOptions so;
      so.name = wo.dir;
      so.max_queue = 16;
      sink = std::make_unique<AsyncSink>(so);
    }
    if (o.vehicle) {
      safety = std::make_unique<LineWriter>(
          (dir / "safety.csv").string(), "t_s,frame_idx,flags,forward,lateral,vertical,yaw_rate");
    }
  }
  // Writes (sync) or queues (async) one capture; returns its files, or none
  // when the sink had to drop it.
  CaptureFiles WriteCapture(const CaptureRecord& rec, const cv::Mat& image,
                            const std::function<void(const std::string&)>& log) {
    if (!sink) return captures->Write(rec, image);
    const CaptureFiles f = captures->PathsFor(rec, !image.empty());
    CaptureWriter* w = captures.get();
    if (sink->Post([w, rec, img = image.clone()] { w->Write(rec, img); })) return f;
    log("capture of frame " + std::to_string(rec.frame_idx) +
        " dropped: the capture writer is behind (" + std::to_string(sink->dropped()) +
        " dropped so far)");
    return CaptureFiles{};
  }
  void Close() {
    if (sink) {
      sink->Flush();
      if (sink->failed()) throw Error(sink->error());
    }
    if (captures) captures->Flush();
    if (events) events->Close();
    if (safety) safety->Close();
  }
};

}  // namespace

MissionResult RunMission(FrameSource* source, const MissionLoopOptions& opts_in) {
  MissionLoopOptions opts = opts_in;
  if (!opts.log) opts.log = DefaultLog;
  if (!opts.make_controller) throw Error("mission: no controller");
  std::unique_ptr<Controller> ctl = opts.make_controller();
  Vehicle* vehicle = opts.vehicle;
  const CommandPath path(opts.command_path);
  const SafetyConfig& safety = path.limiter().config();
  Outputs files(opts);
  CaptureContext ctx = opts.capture;
  ctx.profile = ctl->Name();
  if (ctx.class_names.empty()) ctx.class_names = source->ClassNames();
  // One mission id per run; a restarted controller counts its tracks anew.
  if (ctx.reid.mission_id.empty()) {
    ctx.reid.mission_id = ctx.source + ":" + ctx.profile + ":" + ctx.config_digest.substr(0, 8);
  }
  const std::string mission_id = ctx.reid.mission_id;
  int restarts = 0;

  MissionResult res;
  const double t0 = source->Now();
  double last_perception_s = t0;   // grace at start: the first frame is on its way
  std::deque<FrameInput> history;  // frames the controller saw, newest last
  // The one earlier frame a later capture may name (Controller::
  // HeldCaptureFrame) and its image, kept whatever their age: a live source
  // holds the images of its last few frames only. Bounded: one frame.
  std::optional<FrameInput> held_frame;
  cv::Mat held_image;
  std::optional<FrameInput> newest;  // the newest perceived frame (for ranging)
  // The frame the controller last stepped on: its time and its arrival on
  // the loop clock (the basis of predictions and of decision ages).
  bool has_basis = false;
  double basis_t = 0, basis_available_s = 0;
  std::optional<Observation> obs;
  Command held;  // the newest command, held between perceived frames
  bool finished = false;
  int64_t roster_version = -1;
  Json roster_json;
  double roster_written_s = -1e9;

  // With a vehicle the failsafe supervisor decides first, every tick.
  std::unique_ptr<FailsafeSupervisor> own_supervisor;
  FailsafeSupervisor* supervisor = opts.supervisor;
  std::unique_ptr<FlightGuard> guard;
  std::set<std::string> failsafe_seen;
  if (vehicle) {
    if (!supervisor) {
      own_supervisor = std::make_unique<FailsafeSupervisor>(
          FailsafeFromSafety(safety),
          [log = opts.log](const FailsafeEvent& e) { log("failsafe: " + e.ToLine()); });
      supervisor = own_supervisor.get();
    }
    guard = std::make_unique<FlightGuard>(vehicle, supervisor);
  }

  try {
    while (true) {
      if (Set(opts.stop)) {
        res.end_reason = "signal";
        break;
      }
      if (opts.max_seconds > 0 && source->Now() - t0 >= opts.max_seconds) {
        res.end_reason = "max_seconds";
        break;
      }
      if (!source->Next(&obs)) {
        res.end_reason = source->EndReason();
        break;
      }
      ++res.ticks;
      const double now = source->Now();
      FrameEvent ev;
      ev.tick = res.ticks;
      ev.now_s = now;
      if (obs) {
        ++res.frames_perceived;
        last_perception_s = obs->perceived_s;
        res.perception_ms.push_back(1000.0 * (obs->perceived_s - obs->available_s));
        newest = obs->frame;
        ev.observation = &*obs;
      }

      // The vehicle's side of this tick: the supervisor first (which also
      // moves the heartbeat's age from the vehicle's clock to the loop's).
      GuardInputs g;
      g.now_s = now;
      g.abort = Set(opts.abort);
      g.last_perception_s = last_perception_s;
      bool paused = g.abort;
      bool may_send = true;
      FailsafeDecision fd;
      if (vehicle) {
        if (opts.reengage && opts.reengage->exchange(false)) supervisor->Reengage();
        LoopState ls;
        ls.now_s = now;
        ls.last_perception_s = last_perception_s;
        ls.last_frame_s = source->LastFrameS();
        ls.watch_video = ls.last_frame_s >= 0;
        ls.abort = g.abort;
        if (files.sink && files.sink->failed()) {
          supervisor->Report(FailsafeCondition::kSinkError, files.sink->error());
        }
        FailsafeInputs fi;
        fd = guard->Check(ls, &fi);
        g.telemetry = fi.telemetry;
        g.last_heartbeat_s = fi.last_heartbeat_s;
        may_send = guard->Enforce(fd, now);
        paused = !may_send;
        if (!fd.may_command) failsafe_seen.insert("yield");
        if (fd.action != FailsafeAction::kContinue)
          failsafe_seen.insert(FailsafeActionName(fd.action));
        for (FailsafeCondition c : fd.active) failsafe_seen.insert(FailsafeConditionName(c));
      } else if (obs && obs->frame.telemetry) {
        g.telemetry = *obs->frame.telemetry;
      }
      ev.telemetry = g.telemetry;

      // The appearance check's verdicts that are in by now.
      if (opts.appearance) {
        for (const AppearanceVerdict& v : opts.appearance->Poll(now)) {
          ctl->OnAppearance(v);
          ++res.appearance_verdicts;
        }
      }

      // The controller, on a new frame while the mission runs; between
      // frames (predict) on its tracker's boxes predicted to this tick.
      ControlOutput out;
      bool stepped = false;
      if (obs && !paused && !finished) {
        out = ctl->Step(obs->frame);
        held = out.cmd;
        stepped = true;
        ++res.frames;
        res.last_frame_idx = obs->frame.frame_idx;
        history.push_back(obs->frame);
        if (history.size() > opts.history_frames) history.pop_front();
        const int64_t keep = ctl->HeldCaptureFrame();
        if (keep == obs->frame.frame_idx) {
          held_frame = obs->frame;
          held_image = obs->image;  // shared, not copied: sources hand out a new Mat per frame
        } else if (keep == 0 || (held_frame && held_frame->frame_idx != keep)) {
          held_frame.reset();
          held_image = cv::Mat();
        }
        ev.output = &out;
        has_basis = true;
        basis_t = obs->frame.t;
        basis_available_s = obs->available_s;
      } else if (opts.predict && !obs && !paused && !finished && has_basis) {
        const double t = basis_t + std::max(0.0, now - basis_available_s);
        std::optional<ControlOutput> p =
            ctl->Predict(t, vehicle ? std::optional<Telemetry>(g.telemetry) : std::nullopt);
        if (p) {
          out = std::move(*p);
          out.capture.reset();  // captures need a perceived frame with its image
          held = out.cmd;
          ev.output = &out;
          ev.predicted = true;
          ++res.predicted;
        }
      }

      // The command path, while the supervisor lets the mission command;
      // otherwise the guard has sent its hover (or, yielded, nothing).
      SafetyResult sr;
      if (vehicle && may_send) {
        g.frame = newest ? &*newest : nullptr;
        sr = path.Guard(finished ? Command{} : held, g, vehicle);
        ++res.commands;
        if (sr.hover) ++res.hover_commands;
        if (sr.flags != kSafeOk && !(sr.flags & kStalePerception)) ++res.limited_ticks;
        res.flags_seen |= sr.flags;
        ev.sent = &sr;
        if (sr.flags && files.safety) {
          files.safety->WriteLine(
              Fixed(now - t0, 3) + "," + std::to_string(obs ? obs->frame.frame_idx : 0) + "," +
              sr.Describe() + "," + Fixed(sr.cmd.forward, 3) + "," + Fixed(sr.cmd.lateral, 3) +
              "," + Fixed(sr.cmd.vertical, 3) + "," + Fixed(sr.cmd.yaw_rate, 3));
        }
      } else if (vehicle && fd.may_command && !guard->handed_off()) {
        sr.hover = true;  // the guard's hold
        ++res.commands;
        ++res.hover_commands;
        ev.sent = &sr;
      }

      if (ev.output) {
        // The age of the perception behind the decision as its command goes.
        ev.perception_age_ms = 1000.0 * (source->Now() - basis_available_s);
        ++res.decisions;
        res.decision_age_ms.push_back(ev.perception_age_ms);
      }
      if (stepped) {
        // Exposure (arrival) to command sent, on the loop clock.
        ev.latency_ms = ev.perception_age_ms;
        res.latency_ms.push_back(ev.latency_ms);
        if (files.events) files.events->Write(obs->frame, out, ev.latency_ms);
        // The target's capture first, then every other animal that qualified.
        std::vector<const CaptureDecision*> decided;
        if (out.capture) decided.push_back(&*out.capture);
        for (const CaptureDecision& d : out.also_captured) decided.push_back(&d);
        if (!decided.empty() && vehicle) vehicle->TriggerCamera();
        for (const CaptureDecision* d : decided) {
          MissionCapture c;
          c.decision = *d;
          c.fired_at = obs->frame.frame_idx;
          const int64_t idx = c.decision.frame_idx > 0 ? c.decision.frame_idx : c.fired_at;
          const FrameInput* shot =
              held_frame && held_frame->frame_idx == idx ? &*held_frame : nullptr;
          for (auto it = history.rbegin(); !shot && it != history.rend(); ++it) {
            if (it->frame_idx == idx) {
              shot = &*it;
              break;
            }
          }
          if (!shot) {
            opts.log("capture at frame " + std::to_string(c.fired_at) + " names frame " +
                     std::to_string(idx) + ", no longer held; recorded from the current frame");
            shot = &history.back();
          }
          cv::Mat image;
          if (files.captures && opts.write_images) {
            if (shot->frame_idx == obs->frame.frame_idx && !obs->image.empty()) {
              image = obs->image;
            } else if (held_frame && shot == &*held_frame && !held_image.empty()) {
              image = held_image;
            } else {
              image = source->ImageOf(shot->frame_idx);
            }
            if (image.empty() && !obs->image.empty()) {
              opts.log("capture of frame " + std::to_string(shot->frame_idx) +
                       ": the source no longer holds its image; JSON record only");
            }
          }
          c.record = BuildCaptureRecord(c.decision, *shot, ctx, image);
          if (files.captures) c.files = files.WriteCapture(c.record, image, opts.log);
          // Its crop as a photo of its individual, for the appearance check.
          if (opts.appearance && opts.appearance->WantsReference(d->individual, d->pose)) {
            const cv::Mat& frame = !image.empty()                            ? image
                                   : shot->frame_idx == obs->frame.frame_idx ? obs->image
                                                                             : cv::Mat();
            opts.appearance->AddReference(d->individual, d->pose,
                                          frame.empty() ? source->ImageIn(shot->frame_idx, d->box)
                                                        : CropOfBox(frame, d->box));
          }
          res.captures.push_back(c);
          for (MissionObserver* o : opts.observers) o->OnCapture(res.captures.back());
        }
        // The controller's questions for the appearance check, with the
        // pixels of this frame (rendered on demand in the simulator).
        if (opts.appearance) {
          for (const AppearanceQuery& q : out.appearance) {
            if (!opts.appearance->CanAsk()) {
              ++res.appearance_skipped;
              continue;
            }
            const cv::Mat crop = q.frame_idx == obs->frame.frame_idx && !obs->image.empty()
                                     ? CropOfBox(obs->image, q.box)
                                     : source->ImageIn(q.frame_idx, q.box);
            if (!opts.appearance->Ask(q, crop, now)) ++res.appearance_skipped;
          }
        }
        // The roster, taken anew when it changed, at most once a second of
        // the loop clock and at every capture: to roster.json (atomically)
        // and to the observers (the live view's plan).
        const int64_t v = ctl->RosterVersion();
        if (v >= 0 && v != roster_version && (!decided.empty() || now - roster_written_s >= 1.0)) {
          roster_json = ctl->RosterJson();
          if (!opts.out_dir.empty()) WriteRoster(opts.out_dir, roster_json);
          ev.roster = &roster_json;
          roster_version = v;
          roster_written_s = now;
        }
      }
      for (MissionObserver* o : opts.observers) o->OnFrame(ev);

      if (vehicle && guard->handed_off()) {  // return / land: the autopilot flies now
        res.end_reason = std::string("failsafe_") + FailsafeActionName(fd.action);
        break;
      }
      if (stepped && ctl->Done()) {
        if (opts.when_done == WhenDone::kStop) {
          res.end_reason = "done";
          break;
        }
        if (opts.when_done == WhenDone::kRestart) {
          ctl = opts.make_controller();
          if (opts.appearance) opts.appearance->Reset();  // the new one numbers afresh
          ctx.reid.mission_id = mission_id + "+r" + std::to_string(++restarts);
        } else {
          finished = true;
        }
        held = Command{};
      }
    }
  } catch (const std::exception& e) {
    if (!vehicle) throw;
    if (!opts.hold_on_error) {  // simulation: hover, and the error is the caller's
      vehicle->Hover();
      throw;
    }
    LoopState ls;
    ls.now_s = source->Now();
    ls.last_perception_s = last_perception_s;
    ls.last_frame_s = source->LastFrameS();
    ls.watch_video = ls.last_frame_s >= 0;
    ls.abort = Set(opts.abort);
    guard->OnControlError(e.what(), ls);  // hold (logged), hover first
    res.end_reason = "control_error";
    res.error = e.what();
    opts.log(std::string("control loop: ") + e.what() + "; holding, closing every file");
  } catch (...) {
    if (vehicle) vehicle->Hover();
    throw;
  }
  if (vehicle && !guard->handed_off() && !guard->yielded()) vehicle->Hover();
  if (files.sink) res.captures_dropped = static_cast<int64_t>(files.sink->dropped());
  for (const std::string& f : failsafe_seen) {
    res.failsafe += (res.failsafe.empty() ? "" : "|") + f;
  }
  res.seconds = source->Now() - t0;
  if (ctl->RosterVersion() >= 0) res.roster = ctl->RosterJson();
  if (!opts.out_dir.empty() && ctl->RosterVersion() >= 0 &&
      ctl->RosterVersion() != roster_version) {
    try {
      WriteRoster(opts.out_dir, ctl->RosterJson());
    } catch (const std::exception& e) {
      if (!(opts.hold_on_error && vehicle)) throw;
      opts.log(std::string("roster: ") + e.what());
    }
  }
  if (opts.hold_on_error && vehicle) {
    try {
      files.Close();
    } catch (const std::exception& e) {  // e.g. the disk filled: keep what is finished
      if (res.error.empty()) res.error = e.what();
      if (res.end_reason != "control_error") res.end_reason = "control_error";
      opts.log(std::string("closing the mission files: ") + e.what());
    }
  } else {
    files.Close();
  }
  for (MissionObserver* o : opts.observers) o->OnEnd(res);
  return res;
}

}  // namespace doac
