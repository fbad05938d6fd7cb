#include "ui/mission_view.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "sim/render.h"

namespace doac::ui {

MissionView::MissionView(MissionViewOptions opts) : opts_(std::move(opts)) {}

std::string MissionView::FailsafeText(const SafetyResult& sent) {
  return FailsafeFlags(sent.Describe());
}

void MissionView::OnFrame(const FrameEvent& e) {
  if (!e.observation) return;  // the view moves with perceived frames
  const Observation& obs = *e.observation;
  LiveFrame f;
  f.frame_idx = obs.frame.frame_idx;
  f.t = obs.frame.t;
  f.width = obs.frame.width;
  f.height = obs.frame.height;
  f.image = obs.image;
  if (f.image.empty() && opts_.painter) f.render = opts_.painter(f.frame_idx);
  f.detections = obs.frame.detections;
  f.hold = opts_.hold && opts_.hold->load();
  if (e.output) {
    last_out_ = *e.output;
    f.out = last_out_;
  } else {
    // The controller did not step (paused, or done): no target to show.
    f.out.state = last_out_.state;
  }
  if (f.hold) f.out.state = MissionState::kHold;
  f.telemetry = obs.frame.telemetry ? obs.frame.telemetry : std::optional<Telemetry>(e.telemetry);
  if (e.sent) {
    f.sent = e.sent->cmd;
    f.failsafe = FailsafeText(*e.sent);
  } else {
    f.sent = f.out.cmd;  // replay: logged, not flown
  }
  if (e.roster) f.roster = *e.roster;
  dropped_ += obs.dropped_before;
  f.frames_dropped = dropped_;
  f.latency_ms = e.latency_ms;
  if (opts_.link) {
    f.link = opts_.link();
  } else {
    f.link.connected = true;
  }
  if (opts_.gcs) opts_.gcs->OnFrame(f);
  if (opts_.live) opts_.live->PublishFrame(std::move(f));
}

void MissionView::OnCapture(const MissionCapture& c) {
  if (opts_.gcs) opts_.gcs->OnCapture(c.record, c.files);
  if (opts_.live) opts_.live->PublishCapture(c.record, c.files);
}

void MissionView::OnEnd(const MissionResult& r) {
  if (opts_.gcs) opts_.gcs->OnEnd(r.seconds, r.end_reason);
  if (opts_.live) opts_.live->PublishEnd(r.seconds, r.end_reason);
}

namespace {
std::string Num(double v, int prec) {
  if (!std::isfinite(v)) return "";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
}  // namespace

TrackLog::TrackLog(const std::string& path) : path_(path) {}

void TrackLog::OnFrame(const FrameEvent& e) {
  const Telemetry& t = e.observation && e.observation->frame.telemetry
                           ? *e.observation->frame.telemetry
                           : e.telemetry;
  if (!t.has_local && !t.has_gps) return;
  const double moved = std::sqrt(std::pow(t.north_m - last_n_, 2) +
                                 std::pow(t.east_m - last_e_, 2) + std::pow(t.down_m - last_d_, 2));
  if (any_ && moved < 0.25 && e.now_s - last_t_ < 1.0) return;
  if (!any_) {
    out_ =
        LineWriter(path_, "t_s,frame_idx,north_m,east_m,down_m,lat_deg,lon_deg,alt_rel_m,yaw_rad");
  }
  any_ = true;
  last_t_ = e.now_s, last_n_ = t.north_m, last_e_ = t.east_m, last_d_ = t.down_m;
  const int64_t frame = e.observation ? e.observation->frame.frame_idx : 0;
  out_.WriteLine(Num(e.now_s, 3) + "," + std::to_string(frame) + "," +
                 (t.has_local ? Num(t.north_m, 3) + "," + Num(t.east_m, 3) + "," + Num(t.down_m, 3)
                              : std::string(",,")) +
                 "," +
                 (t.has_gps ? Num(t.lat_deg, 8) + "," + Num(t.lon_deg, 8) : std::string(",")) +
                 "," + Num(t.alt_rel_m, 2) + "," + Num(t.yaw_rad, 4));
}

void TrackLog::OnEnd(const MissionResult&) {
  if (any_) out_.Close();
}

RealTimePacer::RealTimePacer(double speed, std::function<double()> wall,
                             std::function<void(double)> sleep_until)
    : speed_(speed), wall_(std::move(wall)), sleep_until_(std::move(sleep_until)) {
  using Steady = std::chrono::steady_clock;
  if (!wall_) {
    wall_ = [] { return std::chrono::duration<double>(Steady::now().time_since_epoch()).count(); };
  }
  if (!sleep_until_) {
    sleep_until_ = [](double t) {
      std::this_thread::sleep_until(Steady::time_point(
          std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(t))));
    };
  }
}

void RealTimePacer::OnFrame(const FrameEvent& e) {
  if (!started_) {
    started_ = true;
    t0_ = e.now_s;
    wall0_ = wall_();
    return;
  }
  const double due = wall0_ + (e.now_s - t0_) / speed_;
  if (due > wall_()) sleep_until_(due);
}

std::function<std::function<cv::Mat()>(int64_t)> SimExposurePainter(const SimCameraSource* source,
                                                                    int width) {
  CameraConfig small = source->camera().config();
  const double scale = std::min(1.0, static_cast<double>(width) / std::max(1, small.width));
  small.width = std::max(16, static_cast<int>(small.width * scale));
  small.height = std::max(16, static_cast<int>(small.height * scale));
  struct Scene {
    sim::Camera cam;
    std::vector<sim::Bush> bushes;
  };
  auto scene = std::make_shared<const Scene>(Scene{sim::Camera(small), source->world().bushes()});
  return [source, scene](int64_t frame_idx) -> std::function<cv::Mat()> {
    const SimExposure* ex = source->ExposureOf(frame_idx);
    if (!ex) return {};
    return [scene, drone = ex->drone, animals = ex->animals] {
      return sim::RenderView(scene->cam, drone, animals, scene->bushes);
    };
  };
}

OperatorView::OperatorView(const OperatorViewOptions& opts)
    : opts_(opts), hold_(opts.hold ? opts.hold : &own_hold_) {
  if (!opts_.ui.empty()) {
    LiveServerConfig cfg = opts_.server;
    const LiveServerConfig where = ParseUiAddress(opts_.ui, "--ui");
    cfg.host = where.host;
    cfg.port = where.port;
    LiveStateOptions lso;
    lso.hold_flag = hold_;  // the page's HOLD is the loop's pause flag
    live_ = std::make_unique<LiveState>(lso);
    server_ = std::make_unique<LiveServer>(cfg, live_.get());
  }
  if (!opts_.gcs.empty()) {
    mavlink::ParseUdpUrl(opts_.gcs);  // names the flag's value when malformed
    // The vehicle's system id and MAV_COMP_ID_ONBOARD_COMPUTER.
    gcs_link_ = std::make_unique<mavlink::UdpLink>(opts_.gcs, 1, 191);
    mavlink::UdpLink* link = gcs_link_.get();
    gcs_ = std::make_unique<GcsReporter>([link](const mavlink::Message& m) { link->Send(m); });
  }
  if (!opts_.track_csv.empty()) track_ = std::make_unique<TrackLog>(opts_.track_csv);
  if (opts_.speed > 0) pacer_ = std::make_unique<RealTimePacer>(opts_.speed);
}

OperatorView::~OperatorView() {
  // Open pages get a moment to receive the mission's end before the server goes.
  if (server_ && live_->ended()) std::this_thread::sleep_for(std::chrono::milliseconds(1000));
}

std::string OperatorView::url() const { return server_ ? server_->url() : ""; }

void OperatorView::Attach(MissionLoopOptions* lo,
                          std::function<std::function<cv::Mat()>(int64_t)> painter) {
  if (!opts_.hold) lo->abort = hold_;
  if (live_ || gcs_) {
    MissionViewOptions o;
    o.live = live_.get();
    o.gcs = gcs_.get();
    o.hold = hold_;
    o.painter = std::move(painter);
    if (Vehicle* v = lo->vehicle) {
      o.link = [v] {
        const VehicleStatus s = v->GetStatus();
        LiveLink l;
        l.connected = s.connected;
        l.armed = s.armed;
        l.in_control = s.in_control;
        l.mode = s.mode;
        return l;
      };
    }
    view_ = std::make_unique<MissionView>(o);
    lo->observers.push_back(view_.get());
  }
  if (track_) lo->observers.push_back(track_.get());
  if (pacer_) lo->observers.push_back(pacer_.get());
}

}  // namespace doac::ui
