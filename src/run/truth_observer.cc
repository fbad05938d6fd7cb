#include "run/truth_observer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "core/geo.h"
#include "mission/ground_position.h"
#include "sim/world.h"

namespace doac {
namespace {

// Drone speed toward an animal (m/s) that counts as closing in on it.
constexpr double kClosingSpeedMps = 0.2;

std::string Fmt(double v, int prec = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string TruthCsvRow(const SimCapture& c) {
  return Fmt(c.t, 3) + "," + std::to_string(c.frame_idx) + "," + c.reason + "," +
         std::to_string(c.animal_id) + "," + (c.usable ? "1" : "0") + "," + c.why + "," +
         PoseName(c.reported_pose) + "," + (c.animal_id >= 0 ? PoseName(c.true_pose) : "") + "," +
         Fmt(c.rel_azimuth_deg, 1) + "," + Fmt(c.true_box.w(), 0) + "," + Fmt(c.true_box.h(), 0) +
         "," + Fmt(c.depression_deg, 1) + "," + Fmt(c.slant_m, 2) + "," + Fmt(c.drone_n) + "," +
         Fmt(c.drone_e) + "," + Fmt(c.animal_n) + "," + Fmt(c.animal_e) + "," +
         (c.position_error_m >= 0 ? Fmt(c.position_error_m) : "");
}

const char* kTruthHeader =
    "t,frame_idx,reason,animal_id,usable,why,reported_pose,true_pose,rel_azimuth_deg,true_w,"
    "true_h,depression_deg,slant_m,drone_n,drone_e,animal_n,animal_e,position_error_m";

}  // namespace

SimCapture JudgeCapture(const CaptureDecision& decision, double t, int64_t frame_idx,
                        const std::vector<sim::AnimalView>& views,
                        const sim::UsableCriteria& usable) {
  SimCapture c;
  c.t = t;
  c.frame_idx = frame_idx;
  c.reason = decision.reason;
  c.box = decision.box;
  c.reported_pose = decision.pose;
  float best = 0.3f;
  for (const sim::AnimalView& v : views) {
    const float iou = IoU(v.box, c.box);
    if (iou < best) continue;
    best = iou;
    const sim::UsableVerdict verdict = sim::JudgeView(v, usable);
    c.animal_id = v.animal_id;
    c.usable = verdict.usable;
    c.why = verdict.why;
    c.true_box = v.box;
    c.true_pose = v.true_pose;
    c.rel_azimuth_deg = v.rel_azimuth * 180 / M_PI;
    c.depression_deg = v.depression_deg;
    c.slant_m = v.slant_m;
  }
  if (c.animal_id < 0) c.why = "no_animal";
  return c;
}

GroundTruthObserver::GroundTruthObserver(const SimCameraSource* source, const TruthConfig& cfg)
    : source_(source), cfg_(cfg) {
  if (cfg_.out_dir.empty()) return;
  MakeDirs(cfg_.out_dir);
  truth_csv_ = std::make_unique<LineWriter>(cfg_.out_dir + "/captures_truth.csv", kTruthHeader);
  const sim::World& w = source_->world();
  pic_.bushes = w.bushes();
  pic_.animal_paths.resize(w.animals().size());
  pic_.geofence_radius_m = cfg_.geofence_radius_m;
}

void GroundTruthObserver::OnFrame(const FrameEvent& e) {
  const sim::World& w = source_->world();
  const sim::DroneState& d = w.drone();
  // Distances are drone to animal in 3-D (the animal on the ground): a drone
  // 12 m above an animal is 12 m from it.
  double nearest = 1e9;
  bool closing = false;  // inside the standoff and moving toward that animal
  for (const auto& a : w.animals()) {
    const Eigen::Vector3d to_animal(a.pos.x() - d.pos.x(), a.pos.y() - d.pos.y(), -d.pos.z());
    const double dist = to_animal.norm();
    nearest = std::min(nearest, dist);
    if (dist < cfg_.min_standoff_m && dist > 1e-6 &&
        d.vel.dot(to_animal / dist) > kClosingSpeedMps) {
      closing = true;
    }
  }
  tally_.min_distance_m = std::min(tally_.min_distance_m, nearest);
  tally_.herd_size = static_cast<int>(w.animals().size());
  if (e.output && e.output->backoff) ++tally_.backoffs;
  // A violation is the drone's own doing: flying toward an animal that is
  // already inside the standoff. An animal walking up to a hovering drone
  // is not one (it still shows in min_distance_m).
  if (closing && !in_standoff_) ++tally_.standoff_violations;
  in_standoff_ = closing;
  const bool outside = d.pos.head<2>().norm() > cfg_.geofence_radius_m;
  if (outside && !outside_fence_) ++tally_.geofence_violations;
  outside_fence_ = outside;
  if (truth_csv_) {
    if (e.output && e.output->viewpoint) {
      // Each planned viewpoint once (a plan re-scored in place moves a little).
      const ControlOutput::Viewpoint& v = *e.output->viewpoint;
      double n = 0, east = 0;
      GeoToLocal(w.config().origin.lat_deg, w.config().origin.lon_deg, v.lat_deg, v.lon_deg, &n,
                 &east);
      const Eigen::Vector2d at(n, east);
      if (pic_.viewpoints.empty() || pic_.viewpoints.back().flank != v.flank ||
          (pic_.viewpoints.back().pos - at).norm() > 3.0) {
        pic_.viewpoints.push_back({at, v.flank});
      }
    }
    if (e.tick % 15 == 1) pic_.path.push_back({w.t(), d.pos, d.yaw});
    if (e.tick % 30 == 1) {
      for (const auto& a : w.animals()) pic_.animal_paths[a.id].push_back(a.pos);
    }
  }
}

void GroundTruthObserver::OnCapture(const MissionCapture& mc) {
  const SimExposure* ex = source_->ExposureOf(mc.record.frame_idx);
  SimCapture c;
  if (ex) {
    c = JudgeCapture(mc.decision, ex->frame.t, ex->frame.frame_idx, ex->views, cfg_.usable);
    c.drone_n = ex->drone.pos.x(), c.drone_e = ex->drone.pos.y();
    if (c.animal_id >= 0 && c.animal_id < static_cast<int>(ex->animals.size())) {
      c.animal_n = ex->animals[c.animal_id].pos.x();
      c.animal_e = ex->animals[c.animal_id].pos.y();
    }
  } else {
    // The exposure is no longer held: nothing to judge it on.
    c = JudgeCapture(mc.decision, mc.record.t, mc.record.frame_idx, {}, cfg_.usable);
  }
  if (ex && c.animal_id >= 0 && mc.record.animal) {
    // The record's position against where the animal stood at the exposure.
    double lat, lon;
    sim::LocalToGps(source_->world().config().origin, c.animal_n, c.animal_e, &lat, &lon);
    c.position_error_m =
        LatLonDistanceM(lat, lon, mc.record.animal->lat_deg, mc.record.animal->lon_deg);
    tally_.position_errors_m.push_back(c.position_error_m);
  }
  c.image = mc.files.frame_jpg;
  ++tally_.captures;
  if (c.usable) {
    ++tally_.usable_captures;
    usable_ids_.insert(c.animal_id);
    tally_.distinct_usable = static_cast<int>(usable_ids_.size());
    // Usable means within the tolerance of +-90 degrees: the sign says which flank.
    (c.rel_azimuth_deg > 0 ? usable_right_ids_ : usable_left_ids_).insert(c.animal_id);
    tally_.usable_left = static_cast<int>(usable_left_ids_.size());
    tally_.usable_right = static_cast<int>(usable_right_ids_.size());
    int both = 0;
    for (int id : usable_left_ids_) both += usable_right_ids_.count(id) ? 1 : 0;
    tally_.both_flanks_usable = both;
    const int herd = static_cast<int>(source_->world().animals().size());
    if (herd > 0 && tally_.time_to_half_herd_s < 0 && 2 * both >= herd) {
      tally_.time_to_half_herd_s = c.t;
    }
    if (herd > 0 && tally_.time_to_whole_herd_s < 0 && both >= herd) {
      tally_.time_to_whole_herd_s = c.t;
    }
    if (tally_.time_to_first_usable_s < 0) tally_.time_to_first_usable_s = c.t;
  }
  if (truth_csv_) {
    truth_csv_->WriteLine(TruthCsvRow(c));
    pic_.captures.push_back(
        {Eigen::Vector2d(c.drone_n, c.drone_e), Eigen::Vector2d(c.animal_n, c.animal_e), c.usable});
  }
  captures_.push_back(c);
}

void GroundTruthObserver::OnEnd(const MissionResult&) {
  if (!truth_csv_) return;
  truth_csv_->Close();
  const sim::World& w = source_->world();
  pic_.animals_final = w.animals();
  pic_.path.push_back({w.t(), w.drone().pos, w.drone().yaw});
  std::vector<uchar> png;
  cv::imencode(".png", sim::RenderTrajectory(pic_), png);
  WriteFileAtomic(cfg_.out_dir + "/trajectory.png",
                  std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace doac
