// The four formats. Each one is written into a staging folder that is
// renamed into place at the end.
#include <unistd.h>
#include <xlsxwriter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "export/export.h"
#include "export/uuid.h"

namespace doac {
namespace fs = std::filesystem;
namespace {

using Fields = std::vector<std::pair<std::string, Json>>;

struct DateTime {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
};

// "2026-12-16T15:04:05..." or EXIF's "2026:12:16 15:04:05".
std::optional<DateTime> ParseTime(const std::string& s) {
  DateTime d;
  char a, b, c, e, f;
  if (s.size() < 19 || std::sscanf(s.c_str(), "%4d%c%2d%c%2d%c%2d%c%2d%c%2d", &d.year, &a, &d.month,
                                   &b, &d.day, &c, &d.hour, &e, &d.minute, &f, &d.second) != 11) {
    return std::nullopt;
  }
  if (d.month < 1 || d.month > 12 || d.day < 1 || d.day > 31 || d.hour > 23 || d.minute > 59) {
    return std::nullopt;
  }
  return d;
}

// The exposure time: the record's, else the telemetry's, else the JPEG's EXIF.
std::optional<DateTime> CaptureTime(const ExportCapture& c) {
  if (auto t = ParseTime(c.rec.time_utc)) return t;
  if (c.rec.telemetry) {
    if (auto t = ParseTime(c.rec.telemetry->utc)) return t;
  }
  if (!c.image_path.empty()) {
    try {
      return ParseTime(ReadExif(c.image_path).datetime_original);
    } catch (const Error&) {
      return std::nullopt;
    }
  }
  return std::nullopt;
}

std::string CocoTime(const DateTime& d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%02d", d.year, d.month, d.day, d.hour,
                d.minute, d.second);
  return buf;
}

const SpeciesNames& SpeciesOf(const ExportCapture& c, const ExportConfig& cfg) {
  std::string k = cfg.species.empty() ? c.rec.cls_name : cfg.species;
  for (char& ch : k) {
    ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ch == ' ' || ch == '-') ch = '_';
  }
  const auto it = cfg.species_table.find(k);
  if (it == cfg.species_table.end()) {
    throw Error(c.json_path + ": detector class \"" + c.rec.cls_name +
                "\" has no entry in export.species (add one, or pass --species NAME)");
  }
  return it->second;
}

std::string BboxSource(const ExportCapture& c, const ExportConfig& cfg) {
  std::string s = c.rec.detector.empty() ? cfg.bbox_source : c.rec.detector;
  if (s.size() > 128) s.resize(128);
  return s;
}

Pose Viewpoint(const ExportCapture& c) { return c.rec.pose.value_or(c.flank); }

// One Wildbook encounter: one individual, its exported photos.
struct Encounter {
  std::string individual;
  std::vector<const ExportCapture*> photos;
  Fields fields;
};

std::vector<Encounter> Encounters(const std::vector<ExportCapture>& caps, const ExportConfig& cfg,
                                  const std::map<std::string, std::string>& names) {
  std::map<std::string, Encounter> by_ind;
  for (const ExportCapture& c : caps) {
    Encounter& e = by_ind[c.individual];
    e.individual = c.individual;
    e.photos.push_back(&c);
  }
  std::vector<Encounter> out;
  std::set<std::string> boxes;  // file name + box: no two rows carry the same
  for (auto& [ind, e] : by_ind) {
    const ExportCapture& first = *e.photos.front();
    const SpeciesNames& sp = SpeciesOf(first, cfg);
    Fields& f = e.fields;
    // The individual `doac identify` found (Wildbook's MarkedIndividual).
    if (!first.track_individual.empty()) f.emplace_back("MarkedIndividual.individualID", ind);
    f.emplace_back("Encounter.genus", sp.genus);
    f.emplace_back("Encounter.specificEpithet", sp.specific_epithet);
    for (const ExportCapture* p : e.photos) {
      if (const auto t = CaptureTime(*p)) {
        f.emplace_back("Encounter.year", t->year);
        f.emplace_back("Encounter.month", t->month);
        f.emplace_back("Encounter.day", t->day);
        f.emplace_back("Encounter.hour", t->hour);
        f.emplace_back("Encounter.minutes", t->minute);
        break;
      }
    }
    if (!cfg.location_id.empty()) f.emplace_back("Encounter.locationID", cfg.location_id);
    // The animal's position: every fix weighted by 1 / radius^2.
    double wsum = 0, lat = 0, lon = 0;
    for (const ExportCapture* p : e.photos) {
      if (!p->rec.animal) continue;
      const double w =
          1.0 / std::max(0.01, p->rec.animal->uncertainty_m * p->rec.animal->uncertainty_m);
      wsum += w, lat += w * p->rec.animal->lat_deg, lon += w * p->rec.animal->lon_deg;
    }
    if (wsum > 0) {
      f.emplace_back("Encounter.decimalLatitude", lat / wsum);
      f.emplace_back("Encounter.decimalLongitude", lon / wsum);
    }
    const std::string mission =
        first.rec.mission_id.empty() ? first.rec.source : first.rec.mission_id;
    f.emplace_back("Encounter.sightingID", DoacUuid("sighting/" + mission));
    int n = 0;
    for (const ExportCapture* p : e.photos) {
      const PixelBox b = WholePixels(p->rec.box, p->rec.frame_width, p->rec.frame_height);
      const std::string& name = names.at(p->key);
      if (!boxes.insert(name + "#" + b.Text()).second) {
        throw Error(p->json_path + ": the same box of " + name + " is in two rows");
      }
      const std::string slot = "Encounter.mediaAsset" + std::to_string(n);
      f.emplace_back(slot, name);
      f.emplace_back(slot + ".bbox", b.Text());
      f.emplace_back(slot + ".iaClass", SpeciesOf(*p, cfg).animal_type);
      f.emplace_back(slot + ".viewpoint", WildbookViewpoint(Viewpoint(*p)));
      f.emplace_back(slot + ".bboxSource", BboxSource(*p, cfg));
      f.emplace_back("Encounter.quality" + std::to_string(n), p->rec.conf);
      ++n;
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::string Part(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", i);
  return buf;
}

void PlaceImage(const std::string& from, const fs::path& to) {
  std::error_code ec;
  fs::create_hard_link(from, to, ec);
  if (!ec) return;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw Error(to.string() + ": cannot copy the image " + from + ": " + ec.message());
}

void WriteWildbookRows(const std::vector<Encounter>& encs, const ExportConfig& cfg,
                       const fs::path& dir, ExportSummary* sum) {
  for (size_t i = 0, part = 1; i < encs.size(); i += cfg.rows_per_file, ++part) {
    Json rows = Json::array();
    for (size_t k = i; k < std::min(encs.size(), i + cfg.rows_per_file); ++k) {
      Json fields = Json::object();
      for (const auto& [name, v] : encs[k].fields) fields[name] = v;
      rows.push_back(
          {{"clientRowId", DoacUuid("encounter/" + encs[k].individual)}, {"fields", fields}});
    }
    const std::string name = "wildbook-rows-" + Part(static_cast<int>(part)) + ".json";
    WriteFileAtomic((dir / name).string(), Json{{"rows", rows}}.dump(2) + "\n");
    sum->files.push_back(name);
  }
}

void WriteWildbookXlsx(const std::vector<Encounter>& encs, const ExportConfig& cfg,
                       const fs::path& dir, ExportSummary* sum) {
  for (size_t i = 0, part = 1; i < encs.size(); i += cfg.rows_per_file, ++part) {
    const size_t end = std::min(encs.size(), i + cfg.rows_per_file);
    // Columns: every field name in first-seen order.
    std::vector<std::string> cols;
    std::map<std::string, int> col_of;
    for (size_t k = i; k < end; ++k) {
      for (const auto& [name, v] : encs[k].fields) {
        if (col_of.emplace(name, static_cast<int>(cols.size())).second) cols.push_back(name);
      }
    }
    const std::string name = "wildbook-bulk-import-" + Part(static_cast<int>(part)) + ".xlsx";
    const std::string path = (dir / name).string();
    lxw_workbook* wb = workbook_new(path.c_str());
    if (!wb) throw Error(path + ": cannot create the workbook");
    lxw_worksheet* ws = workbook_add_worksheet(wb, nullptr);
    for (size_t c = 0; c < cols.size(); ++c) {
      worksheet_write_string(ws, 0, static_cast<lxw_col_t>(c), cols[c].c_str(), nullptr);
    }
    for (size_t k = i; k < end; ++k) {
      const lxw_row_t row = static_cast<lxw_row_t>(k - i + 1);
      for (const auto& [field, v] : encs[k].fields) {
        const lxw_col_t c = static_cast<lxw_col_t>(col_of[field]);
        if (v.is_number()) {
          worksheet_write_number(ws, row, c, v.get<double>(), nullptr);
        } else {
          worksheet_write_string(ws, row, c, v.get<std::string>().c_str(), nullptr);
        }
      }
    }
    const lxw_error err = workbook_close(wb);
    if (err != LXW_NO_ERROR) throw Error(path + ": " + lxw_strerror(err));
    sum->files.push_back(name);
  }
}

void WriteCoco(const std::vector<ExportCapture>& caps, const ExportConfig& cfg,
               const std::map<std::string, std::string>& names, const fs::path& dir,
               ExportSummary* sum) {
  Json images = Json::array(), anns = Json::array(), cats = Json::array();
  std::map<std::string, int> cat_of;
  int id = 0;
  for (const ExportCapture& c : caps) {
    ++id;
    const SpeciesNames& sp = SpeciesOf(c, cfg);
    if (!cat_of.count(sp.animal_type)) {
      const int cid = static_cast<int>(cat_of.size()) + 1;
      cat_of[sp.animal_type] = cid;
      cats.push_back({{"id", cid}, {"name", sp.animal_type}, {"supercategory", "animal"}});
    }
    const auto t = CaptureTime(c);
    const bool gps = c.rec.telemetry && c.rec.telemetry->has_gps;
    images.push_back({{"id", id},
                      {"file_name", names.at(c.key)},
                      {"width", c.rec.frame_width},
                      {"height", c.rec.frame_height},
                      {"uuid", DoacUuid("image/" + c.key)},
                      {"date_captured", t ? Json(CocoTime(*t)) : Json()},
                      {"gps_lat_captured", gps ? Json(c.rec.telemetry->lat_deg) : Json()},
                      {"gps_lon_captured", gps ? Json(c.rec.telemetry->lon_deg) : Json()}});
    const PixelBox b = WholePixels(c.rec.box, c.rec.frame_width, c.rec.frame_height);
    Json probs = Json();
    if (c.rec.probs) {
      probs = Json::object();
      for (Pose q : AllPoses()) probs[PoseName(q)] = (*c.rec.probs)[static_cast<int>(q)];
    }
    Json a = {{"id", id},
              {"image_id", id},
              {"category_id", cat_of[sp.animal_type]},
              {"bbox", {b.x, b.y, b.w, b.h}},
              {"area", b.w * b.h},
              {"segmentation",
               Json::array({{b.x, b.y, b.x + b.w, b.y, b.x + b.w, b.y + b.h, b.x, b.y + b.h}})},
              {"iscrowd", 0},
              {"uuid", DoacUuid("annotation/" + c.key)},
              {"viewpoint", WildbookViewpoint(Viewpoint(c))},
              {"theta", 0.0},
              {"individual_ids", {DoacUuid("individual/" + c.individual)}},
              {"tracking_id", c.individual},
              {"pose_probabilities", probs},
              {"quality", c.score >= 0 ? Json(c.score) : Json()},
              {"capture_reason", c.rec.reason},
              {"flank", WildbookViewpoint(c.flank)},
              {"detector_score", c.rec.conf}};
    if (c.rec.animal) {
      a["animal_position"] = {{"lat_deg", c.rec.animal->lat_deg},
                              {"lon_deg", c.rec.animal->lon_deg},
                              {"uncertainty_m", c.rec.animal->uncertainty_m}};
    }
    anns.push_back(a);
  }
  const Json coco = {{"info", {{"description", "doac export"}, {"version", "1.0"}}},
                     {"images", images},
                     {"annotations", anns},
                     {"categories", cats}};
  WriteFileAtomic((dir / "annotations.json").string(), coco.dump(2) + "\n");
  sum->files.push_back("annotations.json");
}

void WriteLca(const std::vector<ExportCapture>& caps,
              const std::map<std::string, std::string>& names, const fs::path& dir,
              ExportSummary* sum) {
  std::string csv = "uuid,tracking_id,viewpoint,file_name,bbox_x,bbox_y,bbox_w,bbox_h,quality\n";
  for (const ExportCapture& c : caps) {
    const PixelBox b = WholePixels(c.rec.box, c.rec.frame_width, c.rec.frame_height);
    char q[32] = "";
    if (c.score >= 0) std::snprintf(q, sizeof q, "%.6f", c.score);
    csv += DoacUuid("annotation/" + c.key) + "," + CsvField(c.individual) + "," +
           WildbookViewpoint(Viewpoint(c)) + "," + names.at(c.key) + "," + std::to_string(b.x) +
           "," + std::to_string(b.y) + "," + std::to_string(b.w) + "," + std::to_string(b.h) + "," +
           q + "\n";
  }
  WriteFileAtomic((dir / "annotations.csv").string(), csv);
  sum->files.push_back("annotations.csv");
}

}  // namespace

ExportSummary Export(const std::vector<std::string>& runs, ExportFormat format,
                     const ExportConfig& cfg, const std::string& out_dir) {
  if (out_dir.empty()) throw Error("--out: no output folder given");
  std::error_code ec;
  const fs::path out(out_dir);
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec))) {
    throw Error("--out " + out_dir + ": already exists and is not an empty folder");
  }
  ExportSummary sum;
  std::vector<ExportCapture> all = ReadCaptures(runs);
  ApplyMergedIndividuals(runs, cfg, &all);  // before the best per individual are picked
  sum.captures_read = static_cast<int>(all.size());
  if (all.empty()) {  // an empty annotations.json helps no one
    const std::string who = runs.size() == 1 ? runs[0] + ": holds no capture record"
                                             : "none of the " + std::to_string(runs.size()) +
                                                   " runs holds a capture record";
    throw Error(who + " (captures/*.json); nothing to export");
  }
  std::vector<ExportCapture> with_image;
  for (ExportCapture& c : all) {
    if (c.image_path.empty()) {
      ++sum.skipped_without_image;
      continue;
    }
    if (WholePixels(c.rec.box, c.rec.frame_width, c.rec.frame_height).empty()) {
      throw Error(c.json_path + ": the box lies outside the " + std::to_string(c.rec.frame_width) +
                  "x" + std::to_string(c.rec.frame_height) + " image");
    }
    with_image.push_back(std::move(c));
  }
  const std::vector<ExportCapture> caps = BestPerFlank(std::move(with_image), cfg.frames_per_flank);
  sum.captures_exported = static_cast<int>(caps.size());
  std::map<std::string, std::string> names;
  std::set<std::string> used;
  for (const ExportCapture& c : caps) {
    const std::string n = ExportFileName(c);
    if (!IsValidExportFileName(n) || !used.insert(n).second) {
      throw Error(c.json_path + ": cannot name its image uniquely (" + n + ")");
    }
    names[c.key] = n;
  }
  // Stage everything beside the final folder, then rename it into place.
  const fs::path stage = out.string() + ".partial-" + std::to_string(::getpid());
  fs::remove_all(stage, ec);
  MakeDirs(stage.string());
  try {
    const bool beside = format == ExportFormat::kWildbook || format == ExportFormat::kWildbookXlsx;
    const fs::path img_dir = beside ? stage : stage / "images";
    MakeDirs(img_dir.string());
    for (const ExportCapture& c : caps) PlaceImage(c.image_path, img_dir / names[c.key]);
    if (beside) {
      const std::vector<Encounter> encs = Encounters(caps, cfg, names);
      sum.encounters = static_cast<int>(encs.size());
      if (format == ExportFormat::kWildbook) {
        WriteWildbookRows(encs, cfg, stage, &sum);
      } else {
        WriteWildbookXlsx(encs, cfg, stage, &sum);
      }
    } else if (format == ExportFormat::kCoco) {
      WriteCoco(caps, cfg, names, stage, &sum);
    } else {
      WriteLca(caps, names, stage, &sum);
    }
    if (fs::exists(out, ec)) fs::remove(out, ec);  // an empty folder
    fs::rename(stage, out, ec);
    if (ec)
      throw Error("--out " + out_dir + ": cannot move the export into place: " + ec.message());
  } catch (...) {
    fs::remove_all(stage, ec);
    throw;
  }
  return sum;
}

}  // namespace doac
