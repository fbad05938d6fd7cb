#include "run/sim_source.h"

#include <algorithm>
#include <cmath>

#include "sim/render.h"

namespace doac {

uint64_t SimPerceptionSeed(uint64_t seed) {
  // SplitMix64 of the seed, so neighbouring seeds draw unrelated noise.
  uint64_t x = seed ^ 0x5eedull;
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

SimCameraSource::SimCameraSource(SimPlant* plant, const SimSourceConfig& cfg, uint64_t seed,
                                 bool draw)
    : plant_(plant),
      cfg_(cfg),
      cam_(cfg.camera),
      perception_(cfg.perception, cfg.camera),
      prng_(SimPerceptionSeed(seed)),
      draw_(draw) {
  for (const auto& s : plant->world().config().herd) n_classes_ = std::max(n_classes_, s.cls + 1);
  n_frames_ = static_cast<int64_t>(std::llround(cfg.duration_s * cfg.fps));
}

bool SimCameraSource::Next(std::optional<Observation>* obs) {
  obs->reset();
  if (k_ > 0) plant_->Advance(1.0 / cfg_.fps);  // the command of the last tick flies
  if (k_ >= n_frames_) return false;
  ++k_;
  const sim::World& w = plant_->world();
  SimExposure ex;
  ex.views = cam_.Observe(w);
  sim::Perceived seen = perception_.Perceive(ex.views, n_classes_, prng_);
  ex.frame = std::move(seen.frame);
  ex.animal_of = std::move(seen.animal_of);
  ex.frame.frame_idx = k_;
  ex.frame.t = w.t();
  ex.frame.telemetry = plant_->ExposureTelemetry();
  ex.drone = w.drone();
  ex.animals = w.animals();
  pipeline_.push_back(std::move(ex));
  if (static_cast<int>(pipeline_.size()) <= cfg_.perception.latency_frames) return true;
  history_.push_back(std::move(pipeline_.front()));
  pipeline_.pop_front();
  if (history_.size() > cfg_.history) history_.pop_front();
  Observation o;
  o.frame = history_.back().frame;
  o.available_s = o.frame.t;  // exposure
  o.perceived_s = w.t();
  *obs = std::move(o);
  return true;
}

const SimExposure* SimCameraSource::ExposureOf(int64_t idx) const {
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (it->frame.frame_idx == idx) return &*it;
  }
  return nullptr;
}

cv::Mat SimCameraSource::ImageOf(int64_t idx) {
  const SimExposure* ex = ExposureOf(idx);
  if (!draw_ || !ex) return cv::Mat();
  return sim::RenderView(cam_, ex->drone, ex->animals, plant_->world().bushes());
}

cv::Mat SimCameraSource::ImageIn(int64_t idx, const Box& box) {
  const SimExposure* ex = ExposureOf(idx);
  if (!draw_ || !ex) return cv::Mat();
  const cv::Rect clip(cv::Point(static_cast<int>(box.x1), static_cast<int>(box.y1)),
                      cv::Point(static_cast<int>(box.x2), static_cast<int>(box.y2)));
  return CropOfBox(sim::RenderView(cam_, ex->drone, ex->animals, plant_->world().bushes(), clip),
                   box)
      .clone();
}

}  // namespace doac
