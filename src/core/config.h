// doac's configuration: one YAML (or JSON) document, held as a JSON tree.
// Each module reads its own section with typed getters and built-in defaults
// (see mission/, vehicle/safety.h, sim/), so a missing key means "default"
// and a key of the wrong type is a clear error naming it. Every key is
// declared once in core/config_schema.h, which the commands check a file and
// each --set against before anything runs.
//
//   camera:   {width: 3840, height: 2160, hfov_deg: 69}
//   mission:  {species: zebra, orbit: {...}, ...}
//   safety:   {max_speed_mps: 5, ...}
//   species:  {zebra: {body_length_m: 2.5, ...}, giraffe: {...}}
//   vehicle:  {sysid: 255, ...}
//   sim:      {...}
#ifndef DOAC_CORE_CONFIG_H_
#define DOAC_CORE_CONFIG_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace doac {

using Json = nlohmann::json;

// Reads a YAML or JSON file into a JSON tree. Throws doac::Error naming the
// file (and line, for YAML syntax errors) when it is missing, not a regular
// file, malformed, gives a key twice in one mapping, or nests deeper than 64
// levels or holds more than a million values (recursive or exploding YAML
// aliases).
Json LoadConfigFile(const std::string& path);

// Parses YAML text (JSON is YAML too). `origin` names the text in errors.
Json ParseConfigText(const std::string& text, const std::string& origin);

// Applies one "--set a.b.c=value" override. The value is parsed as YAML
// (so 3, 0.5, true, [1,2] and plain strings all work). Throws doac::Error
// for a malformed override.
void ApplyOverride(Json* config, const std::string& assignment);

// Deep-merges `overlay` into `base` (objects merge, everything else replaces).
void MergeConfig(Json* base, const Json& overlay);

// A short stable digest (16 hex digits) of the configuration, recorded with
// every capture so a result can be traced to the settings that made it.
std::string ConfigDigest(const Json& config);

// Typed getters for a section. `where` is the section's dotted path, used in
// error messages ("mission.orbit.standoff_m: expected a number, got "x"").
double GetNumber(const Json& section, const std::string& key, double def,
                 const std::string& where);
int GetInt(const Json& section, const std::string& key, int def, const std::string& where);
bool GetBool(const Json& section, const std::string& key, bool def, const std::string& where);
std::string GetString(const Json& section, const std::string& key, const std::string& def,
                      const std::string& where);
// The sub-object `key` of `section`, or an empty object when absent.
const Json& GetSection(const Json& section, const std::string& key, const std::string& where);

// Camera intrinsics shared by the mission (distance from box size), the
// simulator and capture metadata.
struct CameraConfig {
  int width = 3840;
  int height = 2160;
  double hfov_deg = 69.0;
  // Focal length in pixels from width and horizontal field of view.
  double FocalPx() const;
};
CameraConfig CameraFromConfig(const Json& config);  // reads section "camera"

}  // namespace doac

#endif  // DOAC_CORE_CONFIG_H_
