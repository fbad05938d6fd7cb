// What doac needs to know about a species: its size (to estimate distance
// from a box) and which views show its surface of interest for
// re-identification. Built-in profiles can be changed and new species added
// in the configuration's "species" section.
#ifndef DOAC_MISSION_SPECIES_H_
#define DOAC_MISSION_SPECIES_H_

#include <map>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"

namespace doac {

struct SpeciesProfile {
  std::string name;
  double body_length_m = 2.5;  // nose to rump, the long side of a lateral view
  double body_height_m = 1.4;  // ground to top of back (or head, giraffe)
  std::vector<Pose> surfaces;  // poses that show the surface of interest
  // Detector class names meaning this species (case-insensitive; a class
  // name containing one of them matches, so "plains_zebra" finds zebra).
  std::vector<std::string> class_names;
  // The views to collect of every individual, one capture goal each (config
  // key "flanks"): [left, right] for the lateral species, so an individual
  // is fully known with both flanks; one side is allowed. Empty: one
  // capture of any surface (elephant). Each flank is one of `surfaces`.
  std::vector<Pose> flanks;
  // The drone distance (m) inside which this species may take flight: the
  // herd planner keeps its paths and viewpoints outside it (key
  // flight_initiation_m; the disturbance distance weighs height above the
  // animal by mission.herd.altitude_weight).
  double flight_initiation_m = 25.0;
  bool Wants(Pose p) const;
  // This profile with `surfaces` narrowed to `goals` (the flanks still
  // missing of one individual); `goals` empty keeps every surface.
  SpeciesProfile WithGoals(const std::vector<Pose>& goals) const;
};

class SpeciesTable {
 public:
  // Built-in zebra, giraffe, tiger, elephant and wild_dog, with every key of
  // the config's "species" section merged on top (a new name adds a species).
  static SpeciesTable FromConfig(const Json& config);
  // Throws doac::Error naming `where` for an unknown species.
  const SpeciesProfile& Get(const std::string& name, const std::string& where) const;
  // The species whose class_names match a detector class name, or nullptr.
  const SpeciesProfile* ForClassName(const std::string& class_name) const;
  std::vector<std::string> Names() const;

 private:
  std::map<std::string, SpeciesProfile> by_name_;
};

// Which profile a target gets: mission.species names one, or "auto" picks
// it from the detector class name (mission.class_names[cls]) and falls back
// to mission.fallback_species (zebra).
class SpeciesSelector {
 public:
  static SpeciesSelector FromConfig(const Json& config);
  const SpeciesProfile& ForClass(int cls) const;

 private:
  SpeciesTable table_;
  bool automatic_ = false;
  std::string fixed_;     // mission.species when not auto
  std::string fallback_;  // mission.fallback_species
  std::vector<std::string> class_names_;
};

}  // namespace doac

#endif  // DOAC_MISSION_SPECIES_H_
