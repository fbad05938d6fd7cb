// Reading capture records back, choosing the best frames, and the naming
// rules every format shares.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "export/export.h"
#include "export/uuid.h"

namespace doac {
namespace fs = std::filesystem;
namespace {

std::string NormaliseClass(std::string s) {
  for (char& c : s) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (c == ' ' || c == '-') c = '_';
  }
  return s;
}

std::map<std::string, SpeciesNames> BuiltInSpecies() {
  const SpeciesNames plains{"Equus", "quagga", "zebra_plains"};
  const SpeciesNames grevys{"Equus", "grevyi", "zebra_grevys"};
  const SpeciesNames reticulated{"Giraffa", "reticulata", "giraffe_reticulated"};
  const SpeciesNames masai{"Giraffa", "tippelskirchi", "giraffe_masai"};
  return {{"zebra", plains},
          {"plains_zebra", plains},
          {"grevys_zebra", grevys},
          {"giraffe", reticulated},
          {"reticulated_giraffe", reticulated},
          {"masai_giraffe", masai},
          {"wild_dog", {"Lycaon", "pictus", "wild_dog"}},
          {"onager", {"Equus", "hemionus", "onager"}}};
}

// --- Record fields, each with a message naming the file and key -----------

const Json& Need(const Json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw Error(where + ": missing \"" + key + "\"");
  return j[key];
}

double Num(const Json& j, const char* key, const std::string& where) {
  const Json& v = Need(j, key, where);
  if (!v.is_number()) throw Error(where + ": \"" + key + "\" must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Error(where + ": \"" + key + "\" must be finite");
  return d;
}

std::string Str(const Json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return "";
  if (!j[key].is_string()) throw Error(where + ": \"" + key + "\" must be a string");
  return j[key].get<std::string>();
}

std::optional<Pose> PoseField(const Json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  if (!j[key].is_string()) throw Error(where + ": \"" + key + "\" must be a pose name");
  const auto p = ParsePose(j[key].get<std::string>());
  if (!p)
    throw Error(where + ": \"" + key + "\": unknown pose \"" + j[key].get<std::string>() + "\"");
  return p;
}

ExportCapture ReadRecord(const fs::path& path) {
  const std::string where = path.string();
  Json j;
  try {
    j = Json::parse(ReadFile(where));
  } catch (const Json::exception& e) {
    throw Error(where + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw Error(where + ": expected a capture record (a JSON object)");
  ExportCapture c;
  CaptureRecord& r = c.rec;
  c.json_path = where;
  r.source = Str(j, "source", where);
  r.profile = Str(j, "profile", where);
  const double frame = Num(j, "frame", where);
  if (!(std::fabs(frame) < 9.2e18)) {  // beyond int64: 2^64-1 would read back as -1
    throw Error(where + ": \"frame\" " + j["frame"].dump() + " is out of range (at most " +
                std::to_string(INT64_MAX) + ")");
  }
  r.frame_idx = static_cast<int64_t>(frame);
  if (j.contains("time_s") && j["time_s"].is_number()) r.t = j["time_s"].get<double>();
  r.reason = Str(j, "reason", where);
  const Json& b = Need(j, "box", where);
  const std::string bw = where + ": box";
  r.box = Box{static_cast<float>(Num(b, "x1", bw)), static_cast<float>(Num(b, "y1", bw)),
              static_cast<float>(Num(b, "x2", bw)), static_cast<float>(Num(b, "y2", bw))};
  const Json& fsz = Need(j, "frame_size", where);
  if (!fsz.is_array() || fsz.size() != 2 || !fsz[0].is_number_integer() ||
      !fsz[1].is_number_integer() || fsz[0].get<int>() <= 0 || fsz[1].get<int>() <= 0) {
    throw Error(where + ": \"frame_size\" must be [width, height] in pixels");
  }
  r.frame_width = fsz[0].get<int>();
  r.frame_height = fsz[1].get<int>();
  r.conf = static_cast<float>(Num(j, "conf", where));
  if (j.contains("cls") && j["cls"].is_number_integer()) r.cls = j["cls"].get<int>();
  r.cls_name = Str(j, "cls_name", where);
  r.track_id =
      j.contains("track_id") && j["track_id"].is_number_integer() ? j["track_id"].get<int>() : -1;
  r.individual_id = j.contains("individual_id") && j["individual_id"].is_number_integer()
                        ? j["individual_id"].get<int>()
                        : -1;
  if (j.contains("target") && j["target"].is_boolean()) r.target = j["target"].get<bool>();
  r.pose = PoseField(j, "pose", where);
  if (j.contains("probabilities") && j["probabilities"].is_object()) {
    PoseProbs p{};
    for (Pose q : AllPoses()) {
      p[static_cast<int>(q)] =
          static_cast<float>(Num(j["probabilities"], PoseName(q), where + ": probabilities"));
    }
    r.probs = p;
  }
  if (j.contains("telemetry") && j["telemetry"].is_object()) {
    const Json& t = j["telemetry"];
    Telemetry tel;
    if (t.contains("lat_deg") && t.contains("lon_deg")) {
      tel.has_gps = true;
      tel.lat_deg = Num(t, "lat_deg", where + ": telemetry");
      tel.lon_deg = Num(t, "lon_deg", where + ": telemetry");
    }
    if (t.contains("alt_rel_m") && t["alt_rel_m"].is_number()) tel.alt_rel_m = t["alt_rel_m"];
    if (t.contains("alt_abs_m") && t["alt_abs_m"].is_number()) tel.alt_abs_m = t["alt_abs_m"];
    tel.utc = Str(t, "time", where + ": telemetry");
    r.telemetry = tel;
  }
  r.config_digest = Str(j, "config_digest", where);
  r.mission_id = Str(j, "mission_id", where);
  r.flank = PoseField(j, "flank", where);
  if (j.contains("quality") && !j["quality"].is_null()) {
    r.quality = QualityFromJson(j["quality"], where + ": quality");
  }
  if (j.contains("animal") && !j["animal"].is_null()) {
    const Json& a = j["animal"];
    const std::string aw = where + ": animal";
    r.animal =
        AnimalFix{Num(a, "lat_deg", aw), Num(a, "lon_deg", aw), Num(a, "uncertainty_m", aw), 0};
    if (a.contains("range_m") && a["range_m"].is_number()) r.animal->range_m = a["range_m"];
    if (std::abs(r.animal->lat_deg) > 90 || std::abs(r.animal->lon_deg) > 180) {
      throw Error(aw + ": latitude or longitude out of range");
    }
  }
  r.time_utc = Str(j, "time_utc", where);
  r.detector = Str(j, "detector", where);
  if (j.contains("files") && j["files"].is_object()) {
    const std::string frame = Str(j["files"], "frame", where + ": files");
    if (!frame.empty()) {
      if (frame.find('/') != std::string::npos || frame == "..") {
        throw Error(where + ": files.frame must be a file name beside the record");
      }
      const fs::path img = path.parent_path() / frame;
      std::error_code ec;
      if (!fs::is_regular_file(img, ec)) {
        throw Error(where + ": names frame " + frame + ", which is missing");
      }
      c.image_path = img.string();
    }
  }
  c.stem = path.stem().string();
  // Records from before mission ids: the source, profile and configuration
  // tell runs apart (the same video replayed twice alike is the same run).
  const std::string run =
      r.mission_id.empty() ? r.source + "|" + r.profile + "|" + r.config_digest : r.mission_id;
  c.key = run + "/" + c.stem;
  c.individual = r.IndividualKey().empty() ? c.key : r.IndividualKey();
  c.flank = r.flank ? *r.flank : r.pose.value_or(Pose::kFront);
  c.score = r.quality ? r.quality->score : -1;
  return c;
}

bool IsRecordFile(const fs::path& p) {
  return p.extension() == ".json" && p.parent_path().filename() == "captures";
}

}  // namespace

ExportConfig ExportConfigFromConfig(const Json& config) {
  const Json& s = GetSection(config, "export", "");
  const std::string w = "export";
  ExportConfig c;
  c.species_table = BuiltInSpecies();
  c.location_id = GetString(s, "location_id", c.location_id, w);
  c.frames_per_flank = GetInt(s, "frames_per_flank", c.frames_per_flank, w);
  c.bbox_source = GetString(s, "bbox_source", c.bbox_source, w);
  c.species = GetString(s, "species_override", c.species, w);
  if (c.frames_per_flank < 1) throw Error(w + ".frames_per_flank: must be at least 1");
  if (c.bbox_source.empty() || c.bbox_source.size() > 128) {
    throw Error(w + ".bbox_source: must be 1 to 128 characters");
  }
  const Json& sp = GetSection(s, "species", w);
  for (auto it = sp.begin(); it != sp.end(); ++it) {
    const std::string k = w + ".species." + it.key();
    if (!it.value().is_object())
      throw Error(k + ": expected {genus, specific_epithet, animal_type}");
    SpeciesNames n;
    n.genus = GetString(it.value(), "genus", "", k);
    n.specific_epithet = GetString(it.value(), "specific_epithet", "", k);
    n.animal_type = GetString(it.value(), "animal_type", "", k);
    if (n.genus.empty() || n.specific_epithet.empty() || n.animal_type.empty()) {
      throw Error(k + ": needs genus, specific_epithet and animal_type");
    }
    c.species_table[NormaliseClass(it.key())] = n;
  }
  if (!c.species.empty() && !c.species_table.count(NormaliseClass(c.species))) {
    throw Error(w + ".species_override: \"" + c.species + "\" is not in export.species");
  }
  return c;
}

ExportFormat ParseExportFormat(const std::string& name) {
  if (name == "wildbook") return ExportFormat::kWildbook;
  if (name == "wildbook-xlsx") return ExportFormat::kWildbookXlsx;
  if (name == "coco") return ExportFormat::kCoco;
  if (name == "lca") return ExportFormat::kLca;
  throw Error("--to " + name + ": unknown format (expected wildbook, wildbook-xlsx, coco or lca)");
}

std::vector<ExportCapture> ReadCaptures(const std::vector<std::string>& runs) {
  std::vector<fs::path> files;
  for (const std::string& run : runs) {
    std::error_code ec;
    const fs::path p(run);
    if (fs::is_regular_file(p, ec)) {
      files.push_back(p);
    } else if (fs::is_directory(p, ec)) {
      bool is_run = false;  // a mission's events.csv or captures/ somewhere inside
      for (auto it = fs::recursive_directory_iterator(p, ec); !ec && it != fs::end(it);
           it.increment(ec)) {
        const std::string name = it->path().filename().string();
        is_run |= name == "events.csv" || (name == "captures" && it->is_directory());
        if (it->is_regular_file() && IsRecordFile(it->path())) files.push_back(it->path());
      }
      if (ec) throw Error(run + ": cannot read the folder: " + ec.message());
      if (!is_run) {
        throw Error(run +
                    ": not a doac run folder (no events.csv or captures/, nor subfolders with "
                    "them)");
      }
    } else {
      throw Error(run + ": no such run folder or capture record");
    }
  }
  std::map<std::string, ExportCapture> by_key;
  for (const fs::path& f : files) {
    ExportCapture c = ReadRecord(f);
    by_key.emplace(c.key, std::move(c));  // the same capture named twice counts once
  }
  std::vector<ExportCapture> out;
  for (auto& [k, c] : by_key) out.push_back(std::move(c));
  return out;
}

std::vector<ExportCapture> BestPerFlank(std::vector<ExportCapture> caps, int k) {
  std::map<std::pair<std::string, int>, std::vector<ExportCapture>> groups;
  for (ExportCapture& c : caps) {
    groups[{c.individual, static_cast<int>(c.flank)}].push_back(std::move(c));
  }
  std::vector<ExportCapture> out;
  for (auto& [g, v] : groups) {
    std::sort(v.begin(), v.end(), [](const ExportCapture& a, const ExportCapture& b) {
      if (a.score != b.score) return a.score > b.score;
      if (a.rec.conf != b.rec.conf) return a.rec.conf > b.rec.conf;
      return a.key < b.key;
    });
    for (int i = 0; i < k && i < static_cast<int>(v.size()); ++i) out.push_back(std::move(v[i]));
  }
  std::sort(out.begin(), out.end(),
            [](const ExportCapture& a, const ExportCapture& b) { return a.key < b.key; });
  return out;
}

std::string WildbookViewpoint(Pose p) {
  std::string s = PoseName(p);
  s.erase(std::remove(s.begin(), s.end(), '-'), s.end());
  return s;
}

std::string PixelBox::Text() const {
  return std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(w) + "," +
         std::to_string(h);
}

PixelBox WholePixels(const Box& b, int image_w, int image_h) {
  auto clamp = [](double v, int hi) { return static_cast<int>(std::clamp(v, 0.0, double(hi))); };
  const int x1 = clamp(std::floor(b.x1), image_w), y1 = clamp(std::floor(b.y1), image_h);
  const int x2 = clamp(std::ceil(b.x2), image_w), y2 = clamp(std::ceil(b.y2), image_h);
  return PixelBox{x1, y1, x2 - x1, y2 - y1};
}

bool IsValidExportFileName(const std::string& n) {
  if (n.empty() || n.size() > 128 || n.size() < 5) return false;
  if (!std::isalnum(static_cast<unsigned char>(n[0]))) return false;
  if (n.compare(n.size() - 4, 4, ".jpg") != 0) return false;
  for (char c : n) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u > 127 || !(std::isalnum(u) || c == '.' || c == '_' || c == '-')) return false;
  }
  return true;
}

std::string ExportFileName(const ExportCapture& c) {
  // The capture's UUID keeps names from different runs apart.
  std::string stem = c.stem;
  for (char& ch : stem) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (u > 127 || !(std::isalnum(u) || ch == '.' || ch == '_' || ch == '-')) ch = '_';
  }
  std::string name = DoacUuid(c.key).substr(0, 8) + "_" + stem;
  if (name.size() > 124) name.resize(124);
  return name + ".jpg";
}

}  // namespace doac
