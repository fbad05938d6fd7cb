// The simulated world: flat ground, animals with behaviour, bushes and one
// multirotor, in a local NED frame (x north, y east, z down, metres) anchored
// at a GPS origin. Another owner (SITL over MAVLink) can step it directly:
//
//   sim::World w(sim::WorldConfigFromConfig(config, scenario), seed);
//   w.Step(dt, body_velocity_setpoint);   // advance drone and animals by dt
//   Telemetry tel = w.GetTelemetry();
//
// Everything random draws from the world's own std::mt19937_64, so one seed
// gives one world history for one command sequence.
#ifndef DOAC_SIM_WORLD_H_
#define DOAC_SIM_WORLD_H_

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"

namespace doac::sim {

// Local tangent plane at a GPS origin (default: near Mpala, Laikipia, Kenya).
struct GeoOrigin {
  double lat_deg = 0.29;
  double lon_deg = 36.90;
  double alt_m = 1800.0;  // ground height above mean sea level
};
// North/east metres to latitude/longitude (equirectangular; fine for < 10 km).
void LocalToGps(const GeoOrigin& o, double north_m, double east_m, double* lat, double* lon);

// Body size and temperament of one species.
struct Species {
  std::string name = "zebra";
  int cls = 0;            // detector class id
  double length_m = 2.5;  // nose to tail (body box)
  double width_m = 0.6;
  double height_m = 1.4;
  double flight_initiation_m = 25.0;  // effective drone distance where flight can start
  double flee_rate_per_s = 0.3;       // hazard at zero distance
  double flee_speed_mps = 4.0;        // trot / run
  double graze_speed_mps = 0.15;
};
// Built-in sizes for zebra, giraffe, onager, wild_dog, gazelle, overridden by
// config section species.<name> (keys body_length_m, body_width_m,
// body_height_m, class_id) and sim.species.<name> (flight_initiation_m,
// flee_rate_per_s, flee_speed_mps, graze_speed_mps). Throws doac::Error for
// an unknown species without a size.
Species SpeciesFromConfig(const Json& config, const std::string& name);

enum class Behaviour { kGraze, kWalk, kVigilant, kFlee };
const char* BehaviourName(Behaviour b);

struct Animal {
  int id = 0;
  Species species;
  Eigen::Vector2d pos{0, 0};  // north, east (m), on the ground
  double heading = 0;         // rad, 0 = north, clockwise
  double speed = 0;           // m/s along heading
  Behaviour behaviour = Behaviour::kGraze;
  double behaviour_until = 0;  // sim time when the behaviour is re-drawn
  int flight_responses = 0;
  // Its coat (sim/coat.h CoatKey of the population seed and its index):
  // appearance only, drawn from no generator the world steps with.
  uint64_t coat = 0;
};

// A bush: a vertical cylinder standing on the ground.
struct Bush {
  Eigen::Vector2d pos{0, 0};
  double radius_m = 1.5;
  double height_m = 2.0;
};

// Herd-level behaviour (rates per second).
struct BehaviourConfig {
  double heading_noise_rps = 0.15;  // random walk of heading while grazing
  double turn_rate_per_s = 0.05;    // rate of larger re-orientations while grazing
  double walk_rate_per_s = 0.01;    // herd starts walking
  double walk_speed_mps = 1.0;
  double walk_duration_s = 20.0;
  double vigilance_rate_per_s = 0.02;  // spontaneous head-up
  double vigilance_duration_s = 6.0;
  double flee_duration_s = 8.0;
  double contagion = 0.5;        // chance a herd mate within 15 m joins a flight
  double altitude_weight = 1.5;  // altitude counts this much in the threat distance
  double flee_scale = 1.0;       // multiplies every species' flee rate (skittish > 1)
  double fid_scale = 1.0;        // multiplies every flight-initiation distance
};

struct DroneConfig {
  double tau_s = 0.4;  // first-order velocity response
  double max_accel_mps2 = 4.0;
  double max_speed_mps = 12.0;  // airframe, before SafetyLimiter
  double max_vertical_mps = 3.0;
  double max_yaw_rate_rps = 1.75;
  double endurance_s = 1500.0;  // hover endurance on a full battery
  double drag_power = 0.01;     // extra drain per (m/s)^2, relative to hover
  double gust_sigma_mps = 0.3;  // wind gusts not rejected by the autopilot
  double gust_tau_s = 2.0;
  double gimbal_pitch_deg = -30.0;  // 0 = horizon, -90 = nadir
  double start_alt_m = 15.0;
  double start_distance_m = 30.0;  // from the herd centre
};

// Where things start: placed from the seed.
struct WorldConfig {
  GeoOrigin origin;
  DroneConfig drone;
  BehaviourConfig behaviour;
  std::vector<Species> herd;     // one entry per animal
  double herd_spread_m = 12.0;   // animals within this radius of the centre
  double herd_distance_m = 0.0;  // herd centre from home (north)
  int bushes = 0;
  double bush_spread_m = 25.0;
  // Who the animals are (their coats), whatever the episode seed: missions
  // with one population seed meet the same individuals (sim.population_seed).
  uint64_t population_seed = 1;
};

struct DroneState {
  Eigen::Vector3d pos{0, 0, -20};  // NED (m); altitude = -pos.z()
  Eigen::Vector3d vel{0, 0, 0};    // NED (m/s), ground-relative
  Eigen::Vector3d gust{0, 0, 0};
  double yaw = 0;        // rad, 0 = north, clockwise
  double battery = 1.0;  // 0..1
  double distance_flown_m = 0;
  double gimbal_pitch_deg = -30;
  double altitude() const { return -pos.z(); }
};

class World {
 public:
  World(const WorldConfig& cfg, uint64_t seed);

  // Advances everything by dt seconds with the drone flying `setpoint`, a
  // body-frame velocity + yaw-rate command in SI units (core/types.h).
  void Step(double dt, const Command& setpoint);

  double t() const { return t_; }
  const DroneState& drone() const { return drone_; }
  DroneState& mutable_drone() { return drone_; }
  const std::vector<Animal>& animals() const { return animals_; }
  const std::vector<Bush>& bushes() const { return bushes_; }
  const WorldConfig& config() const { return cfg_; }
  int flight_responses() const { return flight_responses_; }
  // Telemetry as an autopilot would report it (GPS, local NED, battery).
  Telemetry GetTelemetry() const;
  // Per-second hazard that `a` starts a flight response now (for tests and plots).
  double FleeHazard(const Animal& a) const;
  // Test hook: place things exactly.
  std::vector<Animal>& mutable_animals() { return animals_; }
  std::vector<Bush>& mutable_bushes() { return bushes_; }

 private:
  void StepDrone(double dt, const Command& sp);
  void StepAnimals(double dt);
  void StartFlee(Animal* a);

  WorldConfig cfg_;
  std::mt19937_64 rng_;
  double t_ = 0;
  DroneState drone_;
  std::vector<Animal> animals_;
  std::vector<Bush> bushes_;
  int flight_responses_ = 0;
  double walk_heading_ = 0;  // shared heading while the herd walks
};

// Wraps an angle to (-pi, pi].
double WrapPi(double a);

}  // namespace doac::sim

#endif  // DOAC_SIM_WORLD_H_
