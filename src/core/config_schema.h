// The configuration schema: every key doac reads, declared once, with its
// type, default, allowed range, unit and one line of documentation.
//
// Modules keep reading their own sections with the typed getters of
// core/config.h into their own config structs; the schema is what the edges
// (each command that loads a configuration) check a file or a --set against
// before anything runs:
//
//   Json cfg = LoadConfig("field.yaml", {"safety.max_speed_mps=4"});
//     // throws doac::Error, one line:
//     //   field.yaml: unknown key saftey.max_speed_mps (did you mean safety.max_speed_mps?)
//     //   --set safety.max_speed_mps=1e300: safety.max_speed_mps: 1e+300 is outside (0, 50] m/s
//     //   configuration: mission.orbit.standoff_m (5) must not be less than
//     //     safety.min_standoff_m (10)
//
// From the same table come `doac config --dump-defaults` (which is
// config/default.yaml, byte for byte) and the reference tables in
// docs/config.md (`doac config --markdown`).
//
// Paths are dotted. A `*` stands for any name (species.*.body_length_m: every
// species section), `[]` for every item of a list (sim.herd[].count).
#ifndef DOAC_CORE_CONFIG_SCHEMA_H_
#define DOAC_CORE_CONFIG_SCHEMA_H_

#include <limits>
#include <string>
#include <vector>

#include "core/config.h"

namespace doac {

enum class ConfigType {
  kNumber,      // any number (a whole number is fine)
  kInt,         // a whole number
  kBool,        // true or false
  kString,      // a string, one of `choices` when given
  kStringList,  // a list of strings, each one of `choices` when given
  kClassList,   // a list of detector classes: ids (whole numbers) or names
  kTableList,   // a list of mappings, whose keys are declared as PATH[].KEY
};

// An allowed interval for numbers. Bounds are inclusive unless marked open;
// an infinite bound means "no bound on that side".
struct ConfigRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool Contains(double v) const;
  std::string ToString() const;  // "(0, 50]", "[0, 1]", ">= 0"; "" when unbounded
};

struct ConfigKey {
  std::string path;  // "safety.max_speed_mps"
  ConfigType type = ConfigType::kNumber;
  Json value;         // the default; null: none (filled in by the program, or optional)
  ConfigRange range;  // kNumber and kInt
  std::vector<std::string> choices;  // kString / kStringList: allowed values; kInt: "1", "-1"
  std::string unit;                  // "m/s", "px", ... ("" for none)
  std::string doc;                   // one line
  // The simulator's default where it differs (null: the same). Such keys are
  // written commented out in config/default.yaml, so that the file means the
  // same to doac sim as to doac fly.
  Json sim_value;
};

// A section (a mapping of keys): "mission.orbit", "species.*".
struct ConfigSection {
  std::string path;
  std::string doc;
};

// Everything in declaration order (sections before their keys).
const std::vector<ConfigSection>& ConfigSections();
const std::vector<ConfigKey>& ConfigKeys();

// The schema entry for a concrete dotted key ("species.zebra.body_length_m"
// finds species.*.body_length_m), or nullptr.
const ConfigKey* FindConfigKey(const std::string& path);
// True when `path` names a key or a section (concrete or with `*`).
bool IsConfigPath(const std::string& path);

// The built-in defaults as a configuration tree: every key with a default,
// plus the built-in species (real-drone defaults; see ConfigKey::sim_value).
Json DefaultConfig();
// The same as commented YAML: config/default.yaml is exactly this text.
std::string DefaultConfigYaml();
// The reference tables of docs/config.md (Markdown).
std::string ConfigMarkdown();

// Checks one layer of configuration (a file, a scenario, one --set) against
// the schema: unknown keys and sections (with the closest valid name), types,
// ranges and choices. `origin` starts every message ("field.yaml", "--set
// x=1"). Throws doac::Error.
void CheckConfigLayer(const Json& layer, const std::string& origin);
// Checks the relations between keys of a merged configuration (missing keys
// take their defaults): the orbit standoff is at least the safety standoff,
// the altitude floor is below the ceiling, and so on. Throws doac::Error.
void CheckConfigRelations(const Json& config);

// What every command does with --config and --set: reads `path` (when not
// empty; a regular file, YAML or JSON), checks it, applies and checks each
// override, checks the relations of the result, and returns it (without the
// defaults filled in: modules apply their own).
Json LoadConfig(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace doac

#endif  // DOAC_CORE_CONFIG_SCHEMA_H_
