// The simulated camera as a frame source: each tick the plant's world
// advances one frame (flying the command the loop sent), the camera exposes
// it, and the calibrated perception model (sim/perception_model.h) turns the
// truth into detections. Perception takes `latency_frames` frames, so the
// observation handed over at tick k is the exposure of frame k - latency,
// stamped with the telemetry the vehicle reported at that exposure.
//
// The same source serves the in-process simulator and SITL (LocalPlant or
// SitlPlant, simlink/plant.h), so both draw the same perception noise for the
// same seed.
#ifndef DOAC_RUN_SIM_SOURCE_H_
#define DOAC_RUN_SIM_SOURCE_H_

#include <cstdint>
#include <deque>
#include <random>
#include <vector>

#include "run/frame_source.h"
#include "sim/camera.h"
#include "sim/perception_model.h"
#include "sim/world.h"
#include "simlink/plant.h"

namespace doac {

struct SimSourceConfig {
  double fps = 30;
  double duration_s = 120;  // the source ends after this much sim time
  CameraConfig camera;
  sim::PerceptionModelConfig perception;
  std::vector<std::string> class_names;  // the simulated detector's classes
  size_t history = 600;                  // exposures kept for judging and drawing captures
};

// One exposure and the truth about it.
struct SimExposure {
  FrameInput frame;                    // what perception reported (+ exposure telemetry)
  std::vector<int> animal_of;          // parallel to frame.detections; -1: false positive
  std::vector<sim::AnimalView> views;  // every animal the camera saw
  sim::DroneState drone;
  std::vector<sim::Animal> animals;  // the world at the exposure
};

// The perception PRNG of a simulated mission: one derivation from the seed,
// whatever flies the world.
uint64_t SimPerceptionSeed(uint64_t seed);

class SimCameraSource : public FrameSource {
 public:
  // `plant` must outlive the source. `draw`: ImageOf renders views.
  SimCameraSource(SimPlant* plant, const SimSourceConfig& cfg, uint64_t seed, bool draw);

  bool Next(std::optional<Observation>* obs) override;
  double Now() override { return plant_->world().t(); }
  // The rendered view of an exposure still held (empty unless drawing).
  cv::Mat ImageOf(int64_t frame_idx) override;
  // Renders only `box` (and a margin) of the view: far cheaper than ImageOf.
  cv::Mat ImageIn(int64_t frame_idx, const Box& box) override;
  std::vector<std::string> ClassNames() const override { return cfg_.class_names; }
  std::string EndReason() const override { return "duration"; }

  // An exposure the controller has seen (or null when it is no longer held).
  const SimExposure* ExposureOf(int64_t frame_idx) const;
  const sim::Camera& camera() const { return cam_; }
  const sim::World& world() const { return plant_->world(); }
  int64_t exposures() const { return k_; }

 private:
  SimPlant* plant_;
  SimSourceConfig cfg_;
  sim::Camera cam_;
  sim::PerceptionModel perception_;
  std::mt19937_64 prng_;
  bool draw_;
  int n_classes_ = 1;
  int64_t k_ = 0, n_frames_ = 0;
  std::deque<SimExposure> pipeline_;  // exposed, still being perceived
  std::deque<SimExposure> history_;   // handed over, newest last
};

}  // namespace doac

#endif  // DOAC_RUN_SIM_SOURCE_H_
