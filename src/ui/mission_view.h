// The operator's view of a running mission: a MissionObserver
// (run/mission_loop.h) that feeds the live web view (ui/live_state.h) and
// the ground station (ui/gcs_reporter.h), track.csv for the review page, a
// pacer that flies a simulation in real time for a person to watch, and
// OperatorView, which sets all of them up from the command line's flags:
//
//   ui::OperatorView view({"127.0.0.1:8080", "udp://127.0.0.1:14550", 1.0, "out/track.csv"});
//   std::fprintf(stderr, "doac ui: %s\n", view.url().c_str());
//   view.Attach(&loop_options);                 // observers (+ the hold flag)
//   RunMission(&source, loop_options);
#ifndef DOAC_UI_MISSION_VIEW_H_
#define DOAC_UI_MISSION_VIEW_H_

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "core/atomic_file.h"
#include "mavlink/udp.h"
#include "run/mission_loop.h"
#include "run/sim_source.h"
#include "ui/gcs_reporter.h"
#include "ui/live_state.h"
#include "ui/server.h"

namespace doac::ui {

struct MissionViewOptions {
  LiveState* live = nullptr;   // null: no web view
  GcsReporter* gcs = nullptr;  // null: no ground station
  // The picture of a frame whose observation has none (the simulator draws
  // its views only when asked): returns a function the web server may call
  // later, on its own thread, so it must own everything it draws from.
  std::function<std::function<cv::Mat()>(int64_t frame_idx)> painter;
  // The vehicle link as the page shows it (null: "connected", no mode).
  std::function<LiveLink()> link;
  // The mission loop's pause flag that the operator's hold sets.
  const std::atomic<bool>* hold = nullptr;
};

class MissionView : public MissionObserver {
 public:
  explicit MissionView(MissionViewOptions opts);
  void OnFrame(const FrameEvent& e) override;
  void OnCapture(const MissionCapture& c) override;
  void OnEnd(const MissionResult& r) override;

  // The failsafe text of a command: the watchdogs and limits that changed it
  // ("stale_perception", "geofence|standoff"); "" when none did (speed
  // clamps and the operator's own abort are not failsafes).
  static std::string FailsafeText(const SafetyResult& sent);

 private:
  MissionViewOptions opts_;
  ControlOutput last_out_;
  int64_t dropped_ = 0;
};

// Writes track.csv in a mission folder: the drone's position whenever it
// moved 0.25 m or a second passed (t, frame, NED, GPS, altitude, heading),
// for the review page's plan view.
class TrackLog : public MissionObserver {
 public:
  explicit TrackLog(const std::string& path);
  void OnFrame(const FrameEvent& e) override;
  void OnEnd(const MissionResult& r) override;

 private:
  std::string path_;
  LineWriter out_;  // opened at the first position: a run that never flew leaves no file
  bool any_ = false;
  double last_t_ = 0, last_n_ = 0, last_e_ = 0, last_d_ = 0;
};

// Holds each tick until `speed` times real time has caught up with the
// loop clock: a simulated mission flies in real time (speed 1) or faster.
// `wall` (seconds, default steady clock) and `sleep_until` (default a real
// sleep) are injectable for tests.
class RealTimePacer : public MissionObserver {
 public:
  explicit RealTimePacer(double speed, std::function<double()> wall = {},
                         std::function<void(double)> sleep_until = {});
  void OnFrame(const FrameEvent& e) override;

 private:
  double speed_;
  std::function<double()> wall_;
  std::function<void(double)> sleep_until_;
  bool started_ = false;
  double t0_ = 0, wall0_ = 0;
};

// Draws the simulated camera's exposures for the live view, `width` pixels
// wide (the camera's view at a lower resolution, same field of view). The
// source must outlive the mission; the functions it returns own their data.
std::function<std::function<cv::Mat()>(int64_t)> SimExposurePainter(const SimCameraSource* source,
                                                                    int width);

struct OperatorViewOptions {
  std::string ui;         // --ui [HOST:]PORT; empty: no web view
  std::string gcs;        // --gcs udp://HOST:PORT; empty: no ground station
  double speed = 0;       // > 0: fly the loop clock at this many times real time
  std::string track_csv;  // empty: no track.csv
  // The loop's abort flag (hover, mission paused), which the page's HOLD
  // sets; null: the view's own flag, which Attach makes the loop's.
  std::atomic<bool>* hold = nullptr;
  LiveServerConfig server;  // host and port come from `ui`; the rest is used as is
};

// Everything the operator sees of one mission, set up from the flags.
class OperatorView {
 public:
  // Starts the web server and opens the ground-station link. Throws
  // doac::Error naming the flag for a bad address or a port in use.
  explicit OperatorView(const OperatorViewOptions& opts);
  ~OperatorView();

  // The page's address with its token; "" without --ui.
  std::string url() const;
  // Adds the observers to `lo` (and points lo->abort at the view's own hold
  // flag when the options gave none). `painter` draws frames that come
  // without a picture (SimExposurePainter).
  void Attach(MissionLoopOptions* lo,
              std::function<std::function<cv::Mat()>(int64_t)> painter = {});

 private:
  OperatorViewOptions opts_;
  std::atomic<bool> own_hold_{false};
  std::atomic<bool>* hold_;
  std::unique_ptr<LiveState> live_;
  std::unique_ptr<LiveServer> server_;
  std::unique_ptr<mavlink::UdpLink> gcs_link_;
  std::unique_ptr<GcsReporter> gcs_;
  std::unique_ptr<MissionView> view_;
  std::unique_ptr<TrackLog> track_;
  std::unique_ptr<RealTimePacer> pacer_;
};

}  // namespace doac::ui

#endif  // DOAC_UI_MISSION_VIEW_H_
