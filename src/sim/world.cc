#include "sim/world.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/geo.h"
#include "sim/coat.h"

namespace doac::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
double Normal(std::mt19937_64& rng, double sigma) {
  return std::normal_distribution<double>(0.0, sigma)(rng);
}
// True with probability rate*dt (small dt).
bool Happens(std::mt19937_64& rng, double rate, double dt) {
  return Uniform(rng, 0, 1) < 1.0 - std::exp(-rate * dt);
}

Species BuiltinSpecies(const std::string& name, bool* known) {
  Species s;
  s.name = name;
  *known = true;
  if (name == "zebra") {
    s.cls = 0;
  } else if (name == "giraffe") {
    s.cls = 1, s.length_m = 4.0, s.width_m = 0.9, s.height_m = 4.8;
    s.flight_initiation_m = 30, s.flee_speed_mps = 5, s.graze_speed_mps = 0.2;
  } else if (name == "onager") {
    s.cls = 2, s.length_m = 2.2, s.width_m = 0.55, s.height_m = 1.3;
  } else if (name == "wild_dog") {
    s.cls = 3, s.length_m = 1.1, s.width_m = 0.35, s.height_m = 0.75;
    s.flight_initiation_m = 15, s.flee_speed_mps = 6, s.graze_speed_mps = 0.4;
  } else if (name == "gazelle") {
    s.cls = 4, s.length_m = 1.1, s.width_m = 0.35, s.height_m = 0.9;
    s.flight_initiation_m = 35, s.flee_rate_per_s = 0.5, s.flee_speed_mps = 7;
  } else {
    *known = false;
  }
  return s;
}

}  // namespace

double WrapPi(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a <= 0) a += 2 * M_PI;
  return a - M_PI;
}

void LocalToGps(const GeoOrigin& o, double north_m, double east_m, double* lat, double* lon) {
  LocalToGeo(o.lat_deg, o.lon_deg, north_m, east_m, lat, lon);
}

const char* BehaviourName(Behaviour b) {
  switch (b) {
    case Behaviour::kGraze:
      return "graze";
    case Behaviour::kWalk:
      return "walk";
    case Behaviour::kVigilant:
      return "vigilant";
    case Behaviour::kFlee:
      return "flee";
  }
  return "?";
}

Species SpeciesFromConfig(const Json& config, const std::string& name) {
  bool known = false;
  Species s = BuiltinSpecies(name, &known);
  const Json& all = GetSection(config, "species", "");
  const std::string where = "species." + name;
  const Json& sec = GetSection(all, name, "species");
  if (!known && !sec.contains("body_length_m")) {
    throw Error(where + ": unknown species (give body_length_m, body_width_m, body_height_m)");
  }
  s.length_m = GetNumber(sec, "body_length_m", s.length_m, where);
  s.width_m = GetNumber(sec, "body_width_m", s.width_m, where);
  s.height_m = GetNumber(sec, "body_height_m", s.height_m, where);
  s.cls = GetInt(sec, "class_id", s.cls, where);
  const std::string swhere = "sim.species." + name;
  const Json& simsec =
      GetSection(GetSection(GetSection(config, "sim", ""), "species", "sim"), name, "sim.species");
  s.flight_initiation_m = GetNumber(simsec, "flight_initiation_m", s.flight_initiation_m, swhere);
  s.flee_rate_per_s = GetNumber(simsec, "flee_rate_per_s", s.flee_rate_per_s, swhere);
  s.flee_speed_mps = GetNumber(simsec, "flee_speed_mps", s.flee_speed_mps, swhere);
  s.graze_speed_mps = GetNumber(simsec, "graze_speed_mps", s.graze_speed_mps, swhere);
  if (!(s.length_m > 0 && s.width_m > 0 && s.height_m > 0)) {
    throw Error(where + ": body sizes must be positive");
  }
  return s;
}

World::World(const WorldConfig& cfg, uint64_t seed) : cfg_(cfg), rng_(seed) {
  const Eigen::Vector2d centre(cfg.herd_distance_m, 0.0);
  int id = 0;
  for (const Species& sp : cfg.herd) {
    Animal a;
    a.id = id++;
    a.species = sp;
    a.coat = CoatKey(cfg.population_seed, a.id);
    const double r = cfg.herd_spread_m * std::sqrt(Uniform(rng_, 0, 1));
    const double th = Uniform(rng_, -M_PI, M_PI);
    a.pos = centre + Eigen::Vector2d(r * std::cos(th), r * std::sin(th));
    a.heading = Uniform(rng_, -M_PI, M_PI);
    a.behaviour_until = Uniform(rng_, 5, 30);
    animals_.push_back(a);
  }
  for (int i = 0; i < cfg.bushes; ++i) {
    Bush b;
    const double r = cfg.bush_spread_m * std::sqrt(Uniform(rng_, 0, 1));
    const double th = Uniform(rng_, -M_PI, M_PI);
    b.pos = centre + Eigen::Vector2d(r * std::cos(th), r * std::sin(th));
    b.radius_m = Uniform(rng_, 1.0, 2.5);
    b.height_m = Uniform(rng_, 1.5, 3.0);
    bushes_.push_back(b);
  }
  // The drone starts south-ish of the herd, nose toward it.
  const double bearing = Uniform(rng_, -0.5, 0.5);  // direction from herd to drone, about south
  const double d = cfg.drone.start_distance_m;
  drone_.pos = Eigen::Vector3d(centre.x() - d * std::cos(bearing),
                               centre.y() - d * std::sin(bearing), -cfg.drone.start_alt_m);
  drone_.yaw = WrapPi(bearing + Uniform(rng_, -0.3, 0.3));
  drone_.gimbal_pitch_deg = cfg.drone.gimbal_pitch_deg;
  walk_heading_ = Uniform(rng_, -M_PI, M_PI);
}

void World::Step(double dt, const Command& setpoint) {
  if (!(dt > 0)) return;
  StepDrone(dt, setpoint);
  StepAnimals(dt);
  t_ += dt;
}

void World::StepDrone(double dt, const Command& sp) {
  const DroneConfig& c = cfg_.drone;
  // Yaw: rate-limited integrator.
  const double yr = std::clamp<double>(sp.yaw_rate, -c.max_yaw_rate_rps, c.max_yaw_rate_rps);
  drone_.yaw = WrapPi(drone_.yaw + yr * dt);
  // Desired ground velocity from the body-frame setpoint (autopilot holds
  // altitude when vertical = 0 and rejects the mean wind).
  const double cy = std::cos(drone_.yaw), sy = std::sin(drone_.yaw);
  Eigen::Vector3d want(cy * sp.forward - sy * sp.lateral, sy * sp.forward + cy * sp.lateral,
                       sp.vertical);
  Eigen::Vector2d h = want.head<2>();
  if (h.norm() > c.max_speed_mps) h *= c.max_speed_mps / h.norm();
  want.head<2>() = h;
  want.z() = std::clamp(want.z(), -c.max_vertical_mps, c.max_vertical_mps);
  // First-order response, acceleration-limited.
  Eigen::Vector3d dv = (want - drone_.vel) * (1.0 - std::exp(-dt / c.tau_s));
  const double amax = c.max_accel_mps2 * dt;
  if (dv.norm() > amax) dv *= amax / dv.norm();
  drone_.vel += dv;
  // Gusts: Ornstein-Uhlenbeck disturbance the position loop does not reject.
  const double a = std::exp(-dt / c.gust_tau_s);
  const double s = c.gust_sigma_mps * std::sqrt(1 - a * a);
  for (int i = 0; i < 2; ++i) drone_.gust[i] = a * drone_.gust[i] + Normal(rng_, s);
  drone_.gust.z() = a * drone_.gust.z() + Normal(rng_, 0.3 * s);
  const Eigen::Vector3d ground = drone_.vel + drone_.gust;
  drone_.pos += ground * dt;
  if (drone_.pos.z() > -0.5) drone_.pos.z() = -0.5;  // the ground stops it
  drone_.distance_flown_m += ground.head<2>().norm() * dt;
  const double v2 = ground.squaredNorm();
  drone_.battery = std::max(0.0, drone_.battery - dt / c.endurance_s * (1 + c.drag_power * v2));
}

double World::FleeHazard(const Animal& a) const {
  const BehaviourConfig& b = cfg_.behaviour;
  const double horiz = (drone_.pos.head<2>() - a.pos).norm();
  const double alt = std::max(0.0, drone_.altitude() - a.species.height_m);
  const double eff = std::hypot(horiz, b.altitude_weight * alt);
  const double fid = a.species.flight_initiation_m * b.fid_scale;
  if (eff >= fid) return 0.0;
  const double threat = 1.0 - eff / fid;
  return a.species.flee_rate_per_s * b.flee_scale * threat * threat;
}

void World::StartFlee(Animal* a) {
  a->behaviour = Behaviour::kFlee;
  a->behaviour_until = t_ + cfg_.behaviour.flee_duration_s * Uniform(rng_, 0.7, 1.3);
  const Eigen::Vector2d away = a->pos - drone_.pos.head<2>();
  a->heading = WrapPi(std::atan2(away.y(), away.x()) + Normal(rng_, 0.4));
  a->speed = a->species.flee_speed_mps * Uniform(rng_, 0.8, 1.2);
  ++a->flight_responses;
  ++flight_responses_;
}

void World::StepAnimals(double dt) {
  const BehaviourConfig& b = cfg_.behaviour;
  // Herd walking starts for everyone at once.
  if (Happens(rng_, b.walk_rate_per_s, dt)) {
    walk_heading_ = WrapPi(walk_heading_ + Normal(rng_, 1.0));
    for (Animal& a : animals_) {
      if (a.behaviour == Behaviour::kGraze) {
        a.behaviour = Behaviour::kWalk;
        a.behaviour_until = t_ + b.walk_duration_s * Uniform(rng_, 0.6, 1.4);
      }
    }
  }
  std::vector<int> new_flee;
  for (Animal& a : animals_) {
    const bool was_fleeing = a.behaviour == Behaviour::kFlee;
    if (!was_fleeing && Happens(rng_, FleeHazard(a), dt)) {
      StartFlee(&a);
      new_flee.push_back(a.id);
      continue;
    }
    if (t_ >= a.behaviour_until && a.behaviour != Behaviour::kGraze) {
      a.behaviour = Behaviour::kGraze;
      a.behaviour_until = t_ + Uniform(rng_, 5, 30);
    }
    switch (a.behaviour) {
      case Behaviour::kGraze:
        a.heading = WrapPi(a.heading + Normal(rng_, b.heading_noise_rps * std::sqrt(dt)));
        if (Happens(rng_, b.turn_rate_per_s, dt)) {
          a.heading = WrapPi(a.heading + Uniform(rng_, -M_PI / 2, M_PI / 2));
        }
        a.speed = Happens(rng_, 0.3, dt) ? Uniform(rng_, 0, a.species.graze_speed_mps) : a.speed;
        if (Happens(rng_, b.vigilance_rate_per_s, dt)) {
          a.behaviour = Behaviour::kVigilant;
          a.behaviour_until = t_ + b.vigilance_duration_s * Uniform(rng_, 0.5, 1.5);
        }
        break;
      case Behaviour::kWalk: {
        const double err = WrapPi(walk_heading_ - a.heading);
        a.heading = WrapPi(a.heading + std::clamp(err, -0.5 * dt, 0.5 * dt) +
                           Normal(rng_, 0.05 * std::sqrt(dt)));
        a.speed = b.walk_speed_mps;
        break;
      }
      case Behaviour::kVigilant:
        a.speed = 0;
        break;
      case Behaviour::kFlee:
        break;
    }
    a.pos += a.speed * dt * Eigen::Vector2d(std::cos(a.heading), std::sin(a.heading));
  }
  // Flight is contagious within the herd.
  for (int id : new_flee) {
    for (Animal& o : animals_) {
      if (o.behaviour == Behaviour::kFlee || o.id == id) continue;
      if ((o.pos - animals_[id].pos).norm() < 15.0 && Uniform(rng_, 0, 1) < b.contagion) {
        StartFlee(&o);
      }
    }
  }
}

Telemetry World::GetTelemetry() const {
  Telemetry tel;
  tel.t = t_;
  tel.has_gps = true;
  LocalToGps(cfg_.origin, drone_.pos.x(), drone_.pos.y(), &tel.lat_deg, &tel.lon_deg);
  tel.alt_rel_m = drone_.altitude();
  tel.alt_abs_m = cfg_.origin.alt_m + drone_.altitude();
  tel.has_local = true;
  tel.north_m = drone_.pos.x();
  tel.east_m = drone_.pos.y();
  tel.down_m = drone_.pos.z();
  const Eigen::Vector3d v = drone_.vel + drone_.gust;
  tel.vn = v.x(), tel.ve = v.y(), tel.vd = v.z();
  tel.yaw_rad = drone_.yaw;
  tel.gimbal_pitch_deg = drone_.gimbal_pitch_deg;
  tel.battery_frac = drone_.battery;
  return tel;
}

}  // namespace doac::sim
