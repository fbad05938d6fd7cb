// Pictures of the simulated world, drawn only when a mission writes outputs
// (Monte Carlo runs stay headless):
//  - RenderView: what the camera sees, for capture files. Ground with a metre
//    grid, bushes, animals as striped bodies with a head so the flank shows.
//  - RenderTrajectory: a top-down map of the mission (drone path, animals and
//    their headings and paths, captures marked usable / not usable).
#ifndef DOAC_SIM_RENDER_H_
#define DOAC_SIM_RENDER_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "sim/camera.h"
#include "sim/world.h"

namespace doac::sim {

// A BGR frame of camera resolution. With a `clip` rectangle only the
// pixels inside it are finished (coats and blur: the costly part); outside
// it animals are their plain body colour. A crop of `clip` then equals the
// crop of the whole frame's render (the appearance check renders only the
// boxes it asks about).
cv::Mat RenderView(const Camera& cam, const DroneState& drone, const std::vector<Animal>& animals,
                   const std::vector<Bush>& bushes, const cv::Rect& clip = cv::Rect());

struct TrajectoryPoint {
  double t = 0;
  Eigen::Vector3d drone{0, 0, 0};  // NED
  double yaw = 0;
};
struct TrajectoryCapture {
  Eigen::Vector2d drone{0, 0};
  Eigen::Vector2d animal{0, 0};
  bool usable = false;
};
// A viewpoint the herd survey planned: where, and for which flank.
struct TrajectoryViewpoint {
  Eigen::Vector2d pos{0, 0};  // north, east (m)
  Pose flank = Pose::kLeft;
};

struct TrajectoryPicture {
  std::vector<TrajectoryPoint> path;
  std::vector<TrajectoryViewpoint> viewpoints;
  std::vector<std::vector<Eigen::Vector2d>> animal_paths;  // by animal id
  std::vector<Animal> animals_final;
  std::vector<Bush> bushes;
  std::vector<TrajectoryCapture> captures;
  double geofence_radius_m = 0;
};
// A square PNG-ready BGR image, north up, east right, with a scale bar.
cv::Mat RenderTrajectory(const TrajectoryPicture& pic, int size_px = 1000);

}  // namespace doac::sim

#endif  // DOAC_SIM_RENDER_H_
