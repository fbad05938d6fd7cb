#include "core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string_view>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text.h"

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

// How deep `text` nests, counted before yaml-cpp reads it: its parser
// recurses once per level, so 100,000 `[` would exhaust the stack (or end in
// an unhelpful "bad file"). Block levels are the indentation columns (and
// each `- ` or `? ` of a compact "- - x"), flow levels the open `[` and `{`
// outside quotes, comments and block scalars. Throws
// "ORIGIN: nesting deeper than 64 levels at line L".
void CheckNesting(const std::string& text, const std::string& origin) {
  std::vector<size_t> indents;  // columns of the open block levels
  int flow = 0;                 // open [ and {
  char quote = 0;               // inside a quoted scalar: its quote
  long block_scalar = -1;       // inside a | or > scalar: its parent's column
  int line = 0;
  auto deeper = [&](bool flow_level, size_t col) {
    if (flow_level) {
      ++flow;
    } else {
      if (!indents.empty() && col <= indents.back()) return;
      indents.push_back(col);
    }
    if (static_cast<int>(indents.size()) + flow > kMaxDepth) {
      throw Error(origin + ": nesting deeper than " + std::to_string(kMaxDepth) +
                  " levels at line " + std::to_string(line));
    }
  };
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string_view l(text.data() + start, end - start);
    start = end + 1;
    ++line;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    size_t col = l.find_first_not_of(' ');
    const bool blank = col == std::string_view::npos || l[col] == '#';
    if (block_scalar >= 0) {
      if (blank || static_cast<long>(col) > block_scalar) continue;
      block_scalar = -1;
    }
    if (blank && quote == 0) continue;
    if (col == std::string_view::npos) col = l.size();
    size_t i = quote != 0 || flow > 0 ? 0 : col;
    bool token_start = true;  // where a quote, a [ or a { begins a node
    if (quote == 0 && flow == 0) {
      if (col == 0 && (l.substr(0, 3) == "---" || l.substr(0, 3) == "...") &&
          (l.size() == 3 || l[3] == ' ')) {
        indents.clear();  // a new document
        i = 3;
      } else {
        while (!indents.empty() && indents.back() > col) indents.pop_back();
        deeper(false, col);
      }
    }
    for (; i < l.size(); ++i) {
      const char c = l[i];
      const bool then_space = i + 1 == l.size() || l[i + 1] == ' ';
      if (quote != 0) {
        if (c == '\\' && quote == '"') {
          ++i;
        } else if (c == quote) {
          if (quote == '\'' && i + 1 < l.size() && l[i + 1] == '\'') {
            ++i;  // '' inside '...'
          } else {
            quote = 0;
            token_start = false;
          }
        }
        continue;
      }
      if (c == ' ') {
        token_start = token_start || flow > 0;
        continue;
      }
      if (c == '#' && (i == 0 || l[i - 1] == ' ')) break;  // a comment
      if ((c == '"' || c == '\'') && token_start) {
        quote = c;
        continue;
      }
      if ((c == '[' || c == '{') && (token_start || flow > 0)) {
        deeper(true, i);
        token_start = true;
        continue;
      }
      if (flow > 0) {
        if (c == ']' || c == '}') --flow;
        token_start = c == ',' || c == '[' || c == '{' || c == ':' || c == ']' || c == '}';
        continue;
      }
      if ((c == '-' || c == '?') && token_start && then_space) {
        deeper(false, i + 2);  // "- - x": a level per indicator
        continue;
      }
      if (c == ':' && then_space) {
        token_start = true;
        continue;
      }
      if ((c == '|' || c == '>') && token_start) {
        block_scalar = static_cast<long>(col);
        break;
      }
      token_start = false;
    }
  }
}

struct Walk {
  const std::string& origin;
  int64_t nodes = 0;
};

// `path` is the node's dotted key (for duplicate keys), "" at the top.
Json YamlToJson(const YAML::Node& n, Walk* w, int depth, const std::string& path) {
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
      for (const auto& c : n) {
        a.push_back(YamlToJson(c, w, depth + 1, path + "[" + std::to_string(a.size()) + "]"));
      }
      return a;
    }
    case YAML::NodeType::Map: {
      Json o = Json::object();
      std::map<std::string, int> first_line;  // key -> line it was first given on
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) throw Error(w->origin + ": a mapping key must be a plain name");
        const std::string& key = kv.first.Scalar();
        const std::string key_path = path.empty() ? key : path + "." + key;
        const int line = kv.first.Mark().line + 1;
        const auto [it, fresh] = first_line.emplace(key, line);
        if (!fresh) {
          // YAML forbids it and yaml-cpp would keep the last silently.
          throw Error(w->origin + " line " + std::to_string(line) + ": key `" + key_path +
                      "` given twice (first at line " + std::to_string(it->second) + ")");
        }
        o[key] = YamlToJson(kv.second, w, depth + 1, key_path);
      }
      return o;
    }
  }
  return Json(nullptr);
}

Json YamlToJson(const YAML::Node& n, const std::string& origin) {
  Walk w{origin};
  return YamlToJson(n, &w, 0, "");
}

std::string Quote(const Json& v) { return v.dump(-1, ' ', false, Json::error_handler_t::replace); }

}  // namespace

Json ParseConfigText(const std::string& text, const std::string& origin) {
  const size_t bad = InvalidUtf8At(text);
  if (bad != std::string::npos) {
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%02X", static_cast<unsigned char>(text[bad]));
    throw Error(origin + ": line " +
                std::to_string(1 + std::count(text.begin(), text.begin() + bad, '\n')) +
                ": not UTF-8 text (byte " + hex + ")");
  }
  // NUL and other control bytes (tab, CR and LF aside) are no text either:
  // yaml-cpp turns some of them into bytes that are not UTF-8.
  size_t line_start = 0;
  for (int line = 1; line_start <= text.size(); ++line) {
    size_t end = text.find('\n', line_start);
    if (end == std::string::npos) end = text.size();
    const std::string why =
        NotTextReason(std::string_view(text).substr(line_start, end - line_start));
    if (!why.empty()) throw Error(origin + ": line " + std::to_string(line) + ": " + why);
    line_start = end + 1;
  }
  try {
    CheckNesting(text, origin);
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
    CheckNesting(value, "--set " + assignment);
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
