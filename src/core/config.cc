#include "core/config.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/utf8.h"

namespace doac {
namespace {

// YAML scalars carry no type; resolve them the way YAML 1.2 core schema does.
Json ScalarToJson(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return Json(s);  // quoted: always a string
  if (s == "~" || s == "null" || s == "Null" || s == "NULL" || s.empty()) return Json(nullptr);
  if (s == "true" || s == "True" || s == "TRUE") return Json(true);
  if (s == "false" || s == "False" || s == "FALSE") return Json(false);
  {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (end && *end == '\0' && errno != ERANGE) return Json(static_cast<int64_t>(v));
  }
  {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end && *end == '\0' && std::isfinite(v)) return Json(v);
  }
  return Json(s);
}

// Limits that keep a hostile document from crashing doac: a recursive alias
// (`a: &x [*x]`) nests forever, and aliases of aliases multiply nodes.
constexpr int kMaxDepth = 64;
constexpr int64_t kMaxNodes = 1000000;

struct Walk {
  const std::string& origin;
  int64_t nodes = 0;
};

Json YamlToJson(const YAML::Node& n, Walk* w, int depth) {
  if (depth > kMaxDepth) {
    throw Error(w->origin + ": nested deeper than " + std::to_string(kMaxDepth) +
                " levels (a recursive YAML alias?)");
  }
  if (++w->nodes > kMaxNodes) {
    throw Error(w->origin + ": more than " + std::to_string(kMaxNodes) +
                " values (aliases that expand without end?)");
  }
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return Json(nullptr);
    case YAML::NodeType::Scalar:
      return ScalarToJson(n);
    case YAML::NodeType::Sequence: {
      Json a = Json::array();
      for (const auto& c : n) a.push_back(YamlToJson(c, w, depth + 1));
      return a;
    }
    case YAML::NodeType::Map: {
      Json o = Json::object();
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) throw Error(w->origin + ": a mapping key must be a plain name");
        o[kv.first.Scalar()] = YamlToJson(kv.second, w, depth + 1);
      }
      return o;
    }
  }
  return Json(nullptr);
}

Json YamlToJson(const YAML::Node& n, const std::string& origin) {
  Walk w{origin};
  return YamlToJson(n, &w, 0);
}

std::string Quote(const Json& v) { return v.dump(); }

}  // namespace

Json ParseConfigText(const std::string& text, const std::string& origin) {
  const size_t bad = InvalidUtf8At(text);
  if (bad != std::string::npos) {
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%02X", static_cast<unsigned char>(text[bad]));
    throw Error(origin + ": " + LineOf(text, bad) + ": not UTF-8 text (byte " + hex + ")");
  }
  try {
    YAML::Node root = YAML::Load(text);
    Json j = YamlToJson(root, origin);
    if (j.is_null()) return Json::object();
    if (!j.is_object()) throw Error(origin + ": top level must be a mapping of sections");
    return j;
  } catch (const YAML::Exception& e) {
    throw Error(origin + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Json LoadConfigFile(const std::string& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw Error(path + ": no such file");
  if (std::filesystem::is_directory(st)) {
    throw Error(path + ": is a directory, expected a YAML or JSON file");
  }
  if (!std::filesystem::is_regular_file(st)) {
    throw Error(path + ": not a regular file, expected a YAML or JSON file");
  }
  return ParseConfigText(ReadFile(path), path);
}

void ApplyOverride(Json* config, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error("--set " + assignment + ": expected key.path=value");
  }
  if (InvalidUtf8At(assignment) != std::string::npos) {
    throw Error("--set: not UTF-8 text: " +
                Json(assignment).dump(-1, ' ', true, Json::error_handler_t::replace));
  }
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  Json parsed;
  try {
    YAML::Node n = YAML::Load(value);
    parsed = value.empty() ? Json("") : YamlToJson(n, "--set " + assignment);
  } catch (const YAML::Exception& e) {
    throw Error("--set " + assignment + ": bad value: " + e.msg);
  }
  Json* node = config;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw Error("--set " + assignment + ": empty key component");
    if (!node->is_object()) {
      if (!node->is_null()) throw Error("--set " + assignment + ": " + part + " is not a section");
      *node = Json::object();
    }
    if (dot == std::string::npos) {
      (*node)[part] = parsed;
      return;
    }
    node = &(*node)[part];
    start = dot + 1;
  }
}

void MergeConfig(Json* base, const Json& overlay) {
  if (!overlay.is_object() || !base->is_object()) {
    *base = overlay;
    return;
  }
  for (auto it = overlay.begin(); it != overlay.end(); ++it) {
    MergeConfig(&(*base)[it.key()], it.value());
  }
}

std::string ConfigDigest(const Json& config) {
  // FNV-1a 64 over the canonical dump (nlohmann sorts object keys).
  const std::string s = config.dump();
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

double GetNumber(const Json& section, const std::string& key, double def,
                 const std::string& where) {
  if (!section.is_object() || !section.contains(key) || section[key].is_null()) return def;
  const Json& v = section[key];
  if (!v.is_number()) throw Error(where + "." + key + ": expected a number, got " + Quote(v));
  return v.get<double>();
}

int GetInt(const Json& section, const std::string& key, int def, const std::string& where) {
  if (!section.is_object() || !section.contains(key) || section[key].is_null()) return def;
  const Json& v = section[key];
  if (!v.is_number_integer()) {
    throw Error(where + "." + key + ": expected a whole number, got " + Quote(v));
  }
  if ((v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(INT_MAX)) ||
      (!v.is_number_unsigned() && (v.get<int64_t>() > INT_MAX || v.get<int64_t>() < INT_MIN))) {
    throw Error(where + "." + key + ": " + Quote(v) + " is too large");
  }
  return v.get<int>();
}

bool GetBool(const Json& section, const std::string& key, bool def, const std::string& where) {
  if (!section.is_object() || !section.contains(key) || section[key].is_null()) return def;
  const Json& v = section[key];
  if (!v.is_boolean()) throw Error(where + "." + key + ": expected true or false, got " + Quote(v));
  return v.get<bool>();
}

std::string GetString(const Json& section, const std::string& key, const std::string& def,
                      const std::string& where) {
  if (!section.is_object() || !section.contains(key) || section[key].is_null()) return def;
  const Json& v = section[key];
  if (!v.is_string()) throw Error(where + "." + key + ": expected a string, got " + Quote(v));
  return v.get<std::string>();
}

const Json& GetSection(const Json& section, const std::string& key, const std::string& where) {
  static const Json kEmpty = Json::object();
  if (!section.is_object() || !section.contains(key) || section[key].is_null()) return kEmpty;
  const Json& v = section[key];
  if (!v.is_object()) {
    throw Error((where.empty() ? key : where + "." + key) + ": expected a section (mapping)");
  }
  return v;
}

double CameraConfig::FocalPx() const {
  return 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
}

CameraConfig CameraFromConfig(const Json& config) {
  const Json& s = GetSection(config, "camera", "");
  CameraConfig c;
  c.width = GetInt(s, "width", c.width, "camera");
  c.height = GetInt(s, "height", c.height, "camera");
  c.hfov_deg = GetNumber(s, "hfov_deg", c.hfov_deg, "camera");
  if (c.width <= 0 || c.height <= 0) throw Error("camera: width and height must be positive");
  if (!(c.hfov_deg > 1 && c.hfov_deg < 179)) throw Error("camera.hfov_deg: must be in (1, 179)");
  return c;
}

}  // namespace doac
