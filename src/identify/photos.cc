#include "identify/photos.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "export/export.h"

namespace doac {
namespace fs = std::filesystem;
namespace {

bool IsImageFile(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ".jpg" || e == ".jpeg" || e == ".png";
}

cv::Rect BoxOf(const Box& b, int w, int h) {
  const PixelBox p = WholePixels(b, w, h);
  return cv::Rect(p.x, p.y, p.w, p.h);
}

// Run folders and capture records, through export's reader.
std::vector<Photo> FromRuns(const std::vector<std::string>& runs, int* without_image) {
  std::vector<Photo> out;
  for (const ExportCapture& c : ReadCaptures(runs)) {
    if (c.image_path.empty()) {
      ++*without_image;
      continue;
    }
    const cv::Rect box = BoxOf(c.rec.box, c.rec.frame_width, c.rec.frame_height);
    if (box.area() <= 0) {
      throw Error(c.json_path + ": the box lies outside the " + std::to_string(c.rec.frame_width) +
                  "x" + std::to_string(c.rec.frame_height) + " image");
    }
    const bool known_flank = c.rec.flank || c.rec.pose;
    out.push_back({c.key, c.individual, known_flank ? FlankGroupOf(c.flank) : FlankGroup::kAny,
                   c.image_path, box});
  }
  return out;
}

std::optional<Pose> WildbookPose(const std::string& word) {
  for (Pose p : AllPoses()) {
    if (WildbookViewpoint(p) == word) return p;
  }
  return ParsePose(word);
}

Json ReadJson(const std::string& path) {
  try {
    return Json::parse(ReadFile(path));
  } catch (const Json::exception& e) {
    throw Error(path + ": not valid JSON (" + e.what() + ")");
  }
}

cv::Rect XywhBox(const Json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 4) throw Error(where + ": bbox must be [x, y, width, height]");
  for (const Json& n : v) {
    if (!n.is_number()) throw Error(where + ": bbox must be [x, y, width, height]");
  }
  const cv::Rect r(v[0].get<int>(), v[1].get<int>(), v[2].get<int>(), v[3].get<int>());
  if (r.width <= 0 || r.height <= 0) throw Error(where + ": bbox has no area");
  return r;
}

std::string ImageBeside(const fs::path& dir, const std::string& name, const std::string& where) {
  if (name.empty() || name.find('/') != std::string::npos || name == "..") {
    throw Error(where + ": \"" + name + "\" is not an image file name");
  }
  const fs::path p = dir / name;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) throw Error(where + ": names " + name + ", which is missing");
  return p.string();
}

std::vector<Photo> FromCoco(const fs::path& dir) {
  const std::string path = (dir / "annotations.json").string();
  const Json j = ReadJson(path);
  if (!j.is_object() || !j.contains("images") || !j.contains("annotations") ||
      !j["images"].is_array() || !j["annotations"].is_array()) {
    throw Error(path + ": expected a COCO file with \"images\" and \"annotations\"");
  }
  std::map<int64_t, std::string> file_of;
  for (const Json& im : j["images"]) {
    if (!im.is_object() || !im.contains("id") || !im["id"].is_number_integer() ||
        !im.contains("file_name") || !im["file_name"].is_string()) {
      throw Error(path + ": every image needs an integer \"id\" and a \"file_name\"");
    }
    file_of[im["id"].get<int64_t>()] = im["file_name"].get<std::string>();
  }
  std::vector<Photo> out;
  for (const Json& a : j["annotations"]) {
    const std::string where = path + ": annotation " + (a.contains("id") ? a["id"].dump() : "?");
    if (!a.is_object() || !a.contains("image_id") || !a["image_id"].is_number_integer() ||
        !file_of.count(a["image_id"].get<int64_t>())) {
      throw Error(where + ": \"image_id\" names no image");
    }
    const std::string file = file_of[a["image_id"].get<int64_t>()];
    Photo p;
    p.name = file + "#" + (a.contains("id") ? a["id"].dump() : "");
    p.image_path = ImageBeside(dir / "images", file, where);
    p.box = XywhBox(a.contains("bbox") ? a["bbox"] : Json(), where);
    if (a.contains("tracking_id") && a["tracking_id"].is_string()) {
      p.individual = a["tracking_id"].get<std::string>();
    } else if (a.contains("individual_ids") && a["individual_ids"].is_array() &&
               !a["individual_ids"].empty() && a["individual_ids"][0].is_string()) {
      p.individual = a["individual_ids"][0].get<std::string>();
    }
    if (p.individual.empty()) throw Error(where + ": names no individual (tracking_id)");
    const char* flank_key = a.contains("flank") ? "flank" : "viewpoint";
    if (a.contains(flank_key) && a[flank_key].is_string()) {
      const auto pose = WildbookPose(a[flank_key].get<std::string>());
      if (!pose) throw Error(where + ": unknown " + flank_key + " " + a[flank_key].dump());
      p.flank = FlankGroupOf(pose);
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<Photo> FromWildbookRows(const fs::path& dir, const std::vector<fs::path>& files) {
  std::vector<Photo> out;
  for (const fs::path& f : files) {
    const std::string path = f.string();
    const Json j = ReadJson(path);
    if (!j.is_object() || !j.contains("rows") || !j["rows"].is_array()) {
      throw Error(path + ": expected Wildbook rows {\"rows\": [...]}");
    }
    for (const Json& row : j["rows"]) {
      if (!row.is_object() || !row.contains("clientRowId") || !row["clientRowId"].is_string() ||
          !row.contains("fields") || !row["fields"].is_object()) {
        throw Error(path + ": every row needs \"clientRowId\" and \"fields\"");
      }
      const std::string ind = row["clientRowId"].get<std::string>();
      const Json& fields = row["fields"];
      for (int n = 0;; ++n) {
        const std::string slot = "Encounter.mediaAsset" + std::to_string(n);
        if (!fields.contains(slot)) break;
        const std::string where = path + ": " + ind + ": " + slot;
        if (!fields[slot].is_string()) throw Error(where + ": must be an image file name");
        const std::string file = fields[slot].get<std::string>();
        Photo p;
        p.name = file;
        p.individual = ind;
        p.image_path = ImageBeside(dir, file, where);
        const std::string bb = fields.contains(slot + ".bbox") && fields[slot + ".bbox"].is_string()
                                   ? fields[slot + ".bbox"].get<std::string>()
                                   : "";
        int x, y, w, h;
        if (std::sscanf(bb.c_str(), "%d,%d,%d,%d", &x, &y, &w, &h) != 4 || w <= 0 || h <= 0) {
          throw Error(where + ".bbox: expected \"x,y,width,height\"");
        }
        p.box = cv::Rect(x, y, w, h);
        if (fields.contains(slot + ".viewpoint") && fields[slot + ".viewpoint"].is_string()) {
          const auto pose = WildbookPose(fields[slot + ".viewpoint"].get<std::string>());
          if (!pose) throw Error(where + ".viewpoint: unknown viewpoint");
          p.flank = FlankGroupOf(pose);
        }
        out.push_back(std::move(p));
      }
    }
  }
  return out;
}

std::vector<Photo> FromImageFolder(const std::vector<fs::path>& images, bool need_names) {
  std::vector<Photo> out;
  for (const fs::path& f : images) {
    Photo p;
    p.name = f.string();
    p.image_path = f.string();
    if (!ParsePhotoName(f.stem().string(), &p.individual, &p.flank)) {
      if (need_names) {
        throw Error(f.string() + ": a gallery image must be named <individual>_<flank>_*.jpg" +
                    " (flank: left, right, front, back, a pose name or any)");
      }
      p.individual = f.string();
      p.flank = FlankGroup::kAny;
    }
    out.push_back(std::move(p));
  }
  return out;
}

// One source: whichever kind `path` is.
std::vector<Photo> ReadSource(const std::string& path, bool gallery) {
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_regular_file(p, ec)) {
    if (p.extension() == ".json") {
      int without = 0;
      std::vector<Photo> v = FromRuns({path}, &without);
      if (v.empty()) throw Error(path + ": the capture has no image");
      return v;
    }
    if (IsImageFile(p)) return FromImageFolder({p}, gallery);
    throw Error(path + ": not a run folder, capture record or image");
  }
  if (!fs::is_directory(p, ec)) throw Error(path + ": no such folder or file");
  std::vector<fs::path> images, rows;
  for (const auto& e : fs::directory_iterator(p, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string n = e.path().filename().string();
    if (IsImageFile(e.path())) images.push_back(e.path());
    if (n.rfind("wildbook-rows-", 0) == 0 && e.path().extension() == ".json") {
      rows.push_back(e.path());
    }
  }
  if (ec) throw Error(path + ": cannot read the folder: " + ec.message());
  std::sort(images.begin(), images.end());
  std::sort(rows.begin(), rows.end());
  if (fs::is_regular_file(p / "annotations.json", ec)) return FromCoco(p);
  if (!rows.empty()) return FromWildbookRows(p, rows);
  // A mission's events.csv or captures/ somewhere inside: run folders (the
  // export reader refuses a folder without them).
  bool run_like = false;
  for (auto it = fs::recursive_directory_iterator(p, ec); !ec && it != fs::end(it) && !run_like;
       it.increment(ec)) {
    const std::string n = it->path().filename().string();
    run_like = n == "events.csv" || (n == "captures" && it->is_directory());
  }
  int without = 0;
  std::vector<Photo> v;
  if (run_like) v = FromRuns({path}, &without);
  if (!v.empty()) return v;
  if (without > 0) {
    throw Error(path + ": its " + std::to_string(without) +
                " capture records have no images (record-only replay); nothing to match");
  }
  if (!images.empty()) return FromImageFolder(images, gallery);
  throw Error(path + (gallery ? ": no gallery photos (expected a run folder, a doac export "
                                "(COCO or Wildbook rows) or images <individual>_<flank>_*.jpg)"
                              : ": no captures (expected a run folder with captures/*.json, or "
                                "images)"));
}

void SortUnique(std::vector<Photo>* v) {
  std::sort(v->begin(), v->end(), [](const Photo& a, const Photo& b) { return a.name < b.name; });
  v->erase(std::unique(v->begin(), v->end(),
                       [](const Photo& a, const Photo& b) { return a.name == b.name; }),
           v->end());
}

}  // namespace

bool ParsePhotoName(const std::string& stem, std::string* individual, FlankGroup* flank) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (size_t i = 0; i <= stem.size(); ++i) {
    if (i == stem.size() || stem[i] == '_') {
      parts.push_back(stem.substr(start, i - start));
      start = i + 1;
    }
  }
  for (size_t i = 1; i < parts.size(); ++i) {
    const auto g = ParseFlankGroup(parts[i]);
    if (!g) continue;
    std::string ind = parts[0];
    for (size_t k = 1; k < i; ++k) ind += "_" + parts[k];
    if (ind.empty()) return false;
    *individual = ind;
    *flank = *g;
    return true;
  }
  return false;
}

std::vector<Photo> ReadQueryPhotos(const std::vector<std::string>& paths) {
  if (paths.empty()) throw Error("identify: no query given");
  std::vector<Photo> out;
  for (const std::string& p : paths) {
    std::vector<Photo> v = ReadSource(p, /*gallery=*/false);
    out.insert(out.end(), v.begin(), v.end());
  }
  SortUnique(&out);
  return out;
}

std::vector<Photo> ReadGalleryPhotos(const std::string& path) {
  if (path.empty()) throw Error("--gallery: no gallery given");
  std::vector<Photo> out = ReadSource(path, /*gallery=*/true);
  if (out.empty()) throw Error("--gallery " + path + ": holds no photos");
  SortUnique(&out);
  return out;
}

}  // namespace doac
