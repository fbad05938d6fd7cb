#include "train/dataset.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>

#include "core/closest_name.h"
#include "core/error.h"
#include "core/types.h"

namespace doac {
namespace fs = std::filesystem;

namespace {

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::set<std::string> kExt = {".jpg", ".jpeg", ".png", ".bmp",
                                             ".tif", ".tiff", ".webp"};
  return kExt.count(ext) > 0;
}

// Image files directly inside `dir` (no hidden ones), sorted.
std::vector<std::string> ImagesIn(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename().string()[0] != '.' && IsImageFile(e.path())) {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string Unquote(const std::string& s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') return s.substr(1, s.size() - 2);
  return s;
}

std::string AlnumLower(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  return out;
}

// Checks the image is there and has a format OpenCV can decode (reads the
// signature only; full decoding happens once, when features are cached).
void CheckImage(const std::string& path, const std::string& where) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(where + ": image " + path + " not found");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path + ": unreadable image (cannot open)");
  if (!cv::haveImageReader(path)) {
    throw Error(path + ": unreadable image (not a format OpenCV can decode)");
  }
}

PoseDataset LoadImageFolder(const fs::path& dir) {
  PoseDataset data;
  data.source = dir.string();
  std::vector<fs::path> class_dirs;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory() && e.path().filename().string()[0] != '.') {
      class_dirs.push_back(e.path());
    }
  }
  std::sort(class_dirs.begin(), class_dirs.end());
  if (class_dirs.empty()) {
    throw Error(dir.string() + ": no class sub-folders (expected one folder per pose class)");
  }
  std::map<std::string, std::string> seen;  // label -> folder that gave it
  for (const auto& cd : class_dirs) {
    const std::string label = NormalizeLabel(cd.filename().string(), cd.string());
    if (seen.count(label)) {
      throw Error(cd.string() + ": class '" + label + "' already given by folder " + seen[label]);
    }
    seen[label] = cd.string();
    const std::vector<std::string> files = ImagesIn(cd);
    if (files.empty()) throw Error(cd.string() + ": empty class (no images)");
    for (const auto& f : files) {
      CheckImage(f, cd.string());
      data.images.push_back({f, label});
    }
  }
  return data;
}

PoseDataset LoadCsv(const fs::path& csv) {
  PoseDataset data;
  data.source = csv.string();
  std::ifstream in(csv);
  if (!in) throw Error(csv.string() + ": cannot open");
  const fs::path base = csv.parent_path();
  std::string line;
  int lineno = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = csv.string() + ":" + std::to_string(lineno);
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const size_t comma = t.rfind(',');
    if (comma == std::string::npos) throw Error(where + ": expected 'path,label'");
    const std::string path = Unquote(Trim(t.substr(0, comma)));
    const std::string label = Unquote(Trim(t.substr(comma + 1)));
    if (first && AlnumLower(path) == "path" && AlnumLower(label) == "label") {
      first = false;
      continue;
    }
    first = false;
    if (path.empty()) throw Error(where + ": empty image path");
    const fs::path p = fs::path(path).is_absolute() ? fs::path(path) : base / path;
    const std::string norm = NormalizeLabel(label, where);
    CheckImage(p.string(), where);
    data.images.push_back({p.string(), norm});
  }
  if (data.images.empty()) throw Error(csv.string() + ": no images listed");
  return data;
}

}  // namespace

std::string NormalizeLabel(const std::string& name, const std::string& where) {
  const std::string t = Trim(name);
  if (t.empty()) throw Error(where + ": empty class label");
  if (auto pose = ParsePose(t)) return PoseName(*pose);
  std::string n;
  for (char c : t) {
    if (c == '_' || c == ' ') c = '-';
    n.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  const std::string squeezed = AlnumLower(t);
  for (Pose p : AllPoses()) {
    const std::string pose = AlnumLower(PoseName(p));
    if (squeezed == pose || EditDistance(squeezed, pose) <= 1) {
      throw Error(where + ": unknown label '" + t + "' (did you mean '" + PoseName(p) +
                  "'? extra classes must not look like a pose name)");
    }
  }
  return n;
}

int ClassSet::IndexOf(const std::string& label) const {
  for (int i = 0; i < size(); ++i) {
    if (names[i] == label) return i;
  }
  return -1;
}

int ClassSet::Mirror(int index) const {
  if (auto pose = ParsePose(names[index])) return IndexOf(PoseName(MirrorPose(*pose)));
  return index;
}

bool ClassSet::IsLateral(int index) const {
  auto pose = ParsePose(names[index]);
  return pose && doac::IsLateral(*pose);
}

ClassSet ClassSetFor(const PoseDataset& data) {
  ClassSet cs;
  for (Pose p : AllPoses()) cs.names.push_back(PoseName(p));
  std::set<std::string> extra;
  for (const auto& im : data.images) {
    if (!ParsePose(im.label)) extra.insert(im.label);
  }
  cs.extra.assign(extra.begin(), extra.end());
  cs.names.insert(cs.names.end(), cs.extra.begin(), cs.extra.end());
  return cs;
}

ClassSet ClassSetFromNames(const std::vector<std::string>& names) {
  ClassSet cs;
  for (const auto& n : names) {
    auto pose = ParsePose(n);
    std::string norm = pose ? PoseName(*pose) : n;
    if (!pose) {
      for (char& c : norm) {
        if (c == '_' || c == ' ') c = '-';
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      }
    }
    cs.names.push_back(norm);
  }
  for (const auto& n : cs.names) {
    if (!ParsePose(n)) cs.extra.push_back(n);
  }
  return cs;
}

std::vector<int> LabelIndices(const PoseDataset& data, const ClassSet& classes) {
  std::vector<int> out;
  out.reserve(data.images.size());
  for (const auto& im : data.images) {
    const int i = classes.IndexOf(im.label);
    if (i < 0) {
      throw Error(im.path + ": unknown label '" + im.label + "' (the classifier's classes are " +
                  [&] {
                    std::string s;
                    for (const auto& n : classes.names) s += (s.empty() ? "" : ", ") + n;
                    return s;
                  }() +
                  ")");
    }
    out.push_back(i);
  }
  return out;
}

PoseDataset LoadPoseDataset(const std::string& path) {
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_directory(p, ec)) return LoadImageFolder(p);
  if (fs::is_regular_file(p, ec)) {
    std::string ext = p.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".csv") throw Error(path + ": expected an image folder or a .csv of path,label");
    return LoadCsv(p);
  }
  throw Error(path + ": no such dataset folder or CSV file");
}

std::vector<std::string> ListImages(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir + ": no such image folder");
  std::vector<std::string> files = ImagesIn(dir);
  if (files.empty()) throw Error(dir + ": no images (.jpg .jpeg .png .bmp .tif .tiff .webp)");
  return files;
}

void SplitDataset(const PoseDataset& all, double val_fraction, uint64_t seed, PoseDataset* train,
                  PoseDataset* val) {
  train->source = val->source = all.source;
  train->images.clear();
  val->images.clear();
  std::map<std::string, std::vector<size_t>> by_class;
  for (size_t i = 0; i < all.images.size(); ++i) by_class[all.images[i].label].push_back(i);
  std::mt19937_64 rng(seed);
  std::vector<bool> is_val(all.images.size(), false);
  for (auto& [label, idx] : by_class) {
    std::shuffle(idx.begin(), idx.end(), rng);
    size_t n_val = static_cast<size_t>(val_fraction * idx.size() + 0.5);
    if (val_fraction > 0 && idx.size() >= 2) n_val = std::max<size_t>(n_val, 1);
    n_val = std::min(n_val, idx.size() > 0 ? idx.size() - 1 : 0);
    for (size_t k = 0; k < n_val; ++k) is_val[idx[k]] = true;
  }
  // Keep the original (sorted) order inside each part.
  for (size_t i = 0; i < all.images.size(); ++i) {
    (is_val[i] ? val : train)->images.push_back(all.images[i]);
  }
}

}  // namespace doac
