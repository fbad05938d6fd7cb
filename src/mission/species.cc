#include "mission/species.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/error.h"

namespace doac {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const std::vector<Pose> kLateral = {Pose::kLeft, Pose::kRight};

std::map<std::string, SpeciesProfile> BuiltIns() {
  std::map<std::string, SpeciesProfile> m;
  // Stripes on the flanks; left and right differ, each side is its own ID.
  m["zebra"] = {"zebra", 2.5, 1.4, kLateral, {"zebra"}, kLateral};
  // Coat patches on flank and neck; height to the head.
  m["giraffe"] = {"giraffe", 3.5, 5.0, kLateral, {"giraffe"}, kLateral, 30.0};
  // Flank stripes (head and body about 2 m; boxes often include the tail).
  m["tiger"] = {"tiger", 2.5, 1.0, kLateral, {"tiger"}, kLateral};
  // Ear outlines (notches, tears, veins) show from the front and the sides.
  // One picture of any of them (no flanks to collect).
  const std::vector<Pose> ears = {Pose::kFront, Pose::kFrontLeft, Pose::kLeft, Pose::kRight,
                                  Pose::kFrontRight};
  m["elephant"] = {"elephant", 6.0, 3.0, ears, {"elephant"}, {}, 40.0};
  // Coat patches on the flanks.
  m["wild_dog"] = {"wild_dog", 1.1, 0.7, kLateral, {"wild_dog", "wild dog", "painted"},
                   kLateral,   35.0};
  return m;
}

std::vector<std::string> StringList(const Json& v, const std::string& where) {
  if (!v.is_array()) throw Error(where + ": expected a list of strings");
  std::vector<std::string> out;
  for (const Json& s : v) {
    if (!s.is_string()) throw Error(where + ": expected a list of strings, got " + s.dump());
    out.push_back(s.get<std::string>());
  }
  return out;
}

}  // namespace

bool SpeciesProfile::Wants(Pose p) const {
  return std::find(surfaces.begin(), surfaces.end(), p) != surfaces.end();
}

SpeciesProfile SpeciesProfile::WithGoals(const std::vector<Pose>& goals) const {
  SpeciesProfile p = *this;
  if (!goals.empty()) p.surfaces = goals;
  return p;
}

SpeciesTable SpeciesTable::FromConfig(const Json& config) {
  SpeciesTable t;
  t.by_name_ = BuiltIns();
  const Json& s = GetSection(config, "species", "");
  for (auto it = s.begin(); it != s.end(); ++it) {
    const std::string name = it.key();
    const std::string w = "species." + name;
    if (!it.value().is_object()) throw Error(w + ": expected a section (mapping)");
    const Json& v = it.value();
    SpeciesProfile p;
    const auto found = t.by_name_.find(name);
    if (found != t.by_name_.end()) {
      p = found->second;
    } else {
      p.name = name;
      p.surfaces = kLateral;
      p.class_names = {name};
      p.flanks = kLateral;
    }
    p.body_length_m = GetNumber(v, "body_length_m", p.body_length_m, w);
    p.body_height_m = GetNumber(v, "body_height_m", p.body_height_m, w);
    p.flight_initiation_m = GetNumber(v, "flight_initiation_m", p.flight_initiation_m, w);
    if (!(p.flight_initiation_m >= 0) || !std::isfinite(p.flight_initiation_m)) {
      throw Error(w + ".flight_initiation_m: must be a finite distance of at least 0 m");
    }
    if (!(p.body_length_m > 0) || !(p.body_height_m > 0)) {
      throw Error(w + ": body_length_m and body_height_m must be positive");
    }
    if (v.contains("surfaces") && !v["surfaces"].is_null()) {
      p.surfaces.clear();
      for (const std::string& n : StringList(v["surfaces"], w + ".surfaces")) {
        const auto pose = ParsePose(n);
        if (!pose) throw Error(w + ".surfaces: unknown pose \"" + n + "\"");
        p.surfaces.push_back(*pose);
      }
      if (p.surfaces.empty()) throw Error(w + ".surfaces: needs at least one pose");
    }
    if (v.contains("class_names") && !v["class_names"].is_null()) {
      p.class_names = StringList(v["class_names"], w + ".class_names");
    }
    if (v.contains("flanks") && !v["flanks"].is_null()) {
      p.flanks.clear();
      for (const std::string& n : StringList(v["flanks"], w + ".flanks")) {
        const auto pose = ParsePose(n);
        if (!pose) throw Error(w + ".flanks: unknown pose \"" + n + "\"");
        if (std::find(p.flanks.begin(), p.flanks.end(), *pose) != p.flanks.end()) {
          throw Error(w + ".flanks: \"" + n + "\" is listed twice");
        }
        p.flanks.push_back(*pose);
      }
    }
    // Surfaces changed without flanks: keep only the flanks still wanted.
    std::vector<Pose> kept;
    for (Pose f : p.flanks) {
      if (p.Wants(f)) kept.push_back(f);
    }
    if (kept.size() != p.flanks.size() && v.contains("flanks") && !v["flanks"].is_null()) {
      throw Error(w + ".flanks: every flank must be one of the species' surfaces");
    }
    p.flanks = kept;
    t.by_name_[name] = p;
  }
  return t;
}

const SpeciesProfile& SpeciesTable::Get(const std::string& name, const std::string& where) const {
  const auto it = by_name_.find(name);
  if (it == by_name_.end()) {
    std::string known;
    for (const auto& [n, p] : by_name_) known += (known.empty() ? "" : ", ") + n;
    throw Error(where + ": unknown species \"" + name + "\" (known: " + known + ")");
  }
  return it->second;
}

const SpeciesProfile* SpeciesTable::ForClassName(const std::string& class_name) const {
  const std::string c = Lower(class_name);
  for (const auto& [n, p] : by_name_) {
    for (const std::string& k : p.class_names) {
      if (!k.empty() && c.find(Lower(k)) != std::string::npos) return &p;
    }
  }
  return nullptr;
}

std::vector<std::string> SpeciesTable::Names() const {
  std::vector<std::string> out;
  for (const auto& [n, p] : by_name_) out.push_back(n);
  return out;
}

SpeciesSelector SpeciesSelector::FromConfig(const Json& config) {
  SpeciesSelector s;
  s.table_ = SpeciesTable::FromConfig(config);
  const Json& m = GetSection(config, "mission", "");
  const std::string species = GetString(m, "species", "zebra", "mission");
  s.fallback_ = GetString(m, "fallback_species", "zebra", "mission");
  s.table_.Get(s.fallback_, "mission.fallback_species");
  s.automatic_ = species == "auto";
  if (!s.automatic_) {
    s.table_.Get(species, "mission.species");
    s.fixed_ = species;
  }
  if (m.contains("class_names") && !m["class_names"].is_null()) {
    s.class_names_ = StringList(m["class_names"], "mission.class_names");
  }
  return s;
}

const SpeciesProfile& SpeciesSelector::ForClass(int cls) const {
  if (!automatic_) return table_.Get(fixed_, "mission.species");
  if (cls >= 0 && cls < static_cast<int>(class_names_.size())) {
    if (const SpeciesProfile* p = table_.ForClassName(class_names_[cls])) return *p;
  }
  return table_.Get(fallback_, "mission.fallback_species");
}

}  // namespace doac
