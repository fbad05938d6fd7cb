#include "eval/summary.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/closest_name.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/text.h"

namespace doac {
namespace {

constexpr const char* kHeader6 = "video,frame,capture_type,bbox_w,bbox_h,det_conf";
constexpr const char* kHeader =
    "video,frame,capture_type,bbox_w,bbox_h,det_conf,frames_decoded,frames_expected";

std::string Quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

int64_t ParseCount(const std::string& s, const std::string& where) {
  if (s.empty()) return -1;
  const double v = ParseCsvNumber(s, where);
  if (v < 0 || v != static_cast<double>(static_cast<int64_t>(v))) {
    throw Error(where + ": \"" + s + "\" is not a frame count");
  }
  return static_cast<int64_t>(v);
}

std::string CountText(int64_t n) { return n < 0 ? "" : std::to_string(n); }

// A finite number in [lo, hi] in field `field` of the row at `where`.
double RangedNumber(const std::string& s, const std::string& field, double lo, double hi,
                    const std::string& what, const std::string& where) {
  const double v = ParseCsvNumber(s, where + ": " + field);
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    throw Error(where + ": " + field + ": \"" + s + "\" is not " + what);
  }
  return v;
}

// "abs_500x500" style: abs_<w>x<h>, both positive numbers (as %g writes them).
bool IsAbsCaptureType(const std::string& t) {
  if (t.rfind("abs_", 0) != 0) return false;
  const size_t x = t.find('x', 4);
  if (x == std::string::npos) return false;
  auto positive = [](const std::string& n) {
    if (n.empty() || !std::isdigit(static_cast<unsigned char>(n[0]))) return false;
    char* end = nullptr;
    const double v = std::strtod(n.c_str(), &end);
    return *end == '\0' && std::isfinite(v) && v > 0;
  };
  return positive(t.substr(4, x - 4)) && positive(t.substr(x + 1));
}

}  // namespace

bool IsDamaged(const SummaryRow& r) {
  return r.frames_expected > 0 && r.frames_decoded >= 0 && r.frames_decoded < r.frames_expected;
}

void RecordDecodeStats(const DecodeStats& s, SummaryRow* row) {
  if (!s.at_end) return;
  row->frames_decoded = s.decoded;
  row->frames_expected = s.expected;
}

bool IsSuccess(const std::string& t) { return t == "ratio_threshold" || t == "abs_500x500"; }
bool IsTimeout(const std::string& t) { return t == "timeout_best_effort"; }

std::string CaptureTypeError(const std::string& t) {
  static const std::vector<std::string> kNames = {"none", "ratio_threshold", "abs_500x500",
                                                  "timeout_best_effort"};
  if (std::find(kNames.begin(), kNames.end(), t) != kNames.end() || IsAbsCaptureType(t)) {
    return "";
  }
  std::string why = "unknown capture type \"" + t + "\"";
  const std::string close = ClosestName(t, kNames);
  if (!close.empty()) why += " (did you mean \"" + close + "\"?)";
  return why + "; known: none, ratio_threshold, abs_<w>x<h> (e.g. abs_500x500), " +
         "timeout_best_effort";
}

std::string SummaryCsv(const std::vector<SummaryRow>& rows) {
  std::string s = std::string(kHeader) + "\n";
  for (const SummaryRow& r : rows) {
    s += Quote(r.video) + "," + std::to_string(r.frame) + "," + Quote(r.capture_type) + "," +
         FormatNumber("%.1f", r.bbox_w) + "," + FormatNumber("%.1f", r.bbox_h) + "," +
         FormatNumber("%.4f", r.det_conf) + "," + CountText(r.frames_decoded) + "," +
         CountText(r.frames_expected) + "\n";
  }
  return s;
}

void WriteSummaryCsv(const std::string& path, const std::vector<SummaryRow>& rows) {
  WriteFileAtomic(path, SummaryCsv(rows));
}

std::vector<SummaryRow> ReadSummaryCsv(const std::string& path) {
  const std::string text = ReadFile(path);
  size_t pos = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // UTF-8 BOM (spreadsheets)
  int line = 1;
  std::vector<std::string> f;
  std::vector<SummaryRow> rows;
  size_t columns = 0;
  bool header = true;
  while (true) {
    const int first_line = line;
    if (!NextCsvRecord(text, &pos, &line, &f)) break;
    const std::string where = path + ":" + std::to_string(first_line);
    if (header) {
      std::string joined;
      for (size_t k = 0; k < f.size(); ++k) joined += (k ? "," : "") + f[k];
      if (joined != kHeader && joined != kHeader6) {
        throw Error(where + ": not a summary.csv (expected \"" + kHeader + "\")");
      }
      columns = f.size();
      header = false;
      continue;
    }
    if (f.size() == 1 && f[0].empty()) continue;  // blank line
    if (f.size() != columns) {
      throw Error(where + ": expected " + std::to_string(columns) + " fields, got " +
                  std::to_string(f.size()));
    }
    // Every value is checked here, where summaries enter doac (replay rows,
    // shard files, hand-edited files): nothing non-finite or negative ever
    // reaches the aggregates.
    SummaryRow r;
    r.video = f[0];
    const char* frame_what = "a frame number (an integer >= 0)";
    const double frame = RangedNumber(f[1], "frame", 0, 1e15, frame_what, where);
    if (frame != std::floor(frame)) {
      throw Error(where + ": frame: \"" + f[1] + "\" is not " + frame_what);
    }
    r.frame = static_cast<int64_t>(frame);
    r.capture_type = f[2];
    const std::string type_error = CaptureTypeError(r.capture_type);
    if (!type_error.empty()) throw Error(where + ": capture_type: " + type_error);
    const char* side = "a box side in px (a finite number in [0, 1e6])";
    r.bbox_w = RangedNumber(f[3], "bbox_w", 0, 1e6, side, where);
    r.bbox_h = RangedNumber(f[4], "bbox_h", 0, 1e6, side, where);
    r.det_conf =
        RangedNumber(f[5], "det_conf", 0, 1, "a detector confidence (a number in [0, 1])", where);
    if (columns == 8) {
      r.frames_decoded = ParseCount(f[6], where + ": frames_decoded");
      r.frames_expected = ParseCount(f[7], where + ": frames_expected");
    }
    rows.push_back(r);
  }
  if (header) throw Error(path + ": empty file (not a summary.csv)");
  return rows;
}

void MarkSourceFinished(const std::string& source_dir, const SummaryRow& row) {
  WriteSummaryCsv((std::filesystem::path(source_dir) / kSourceRowFile).string(), {row});
}

void ForgetFinishedSource(const std::string& source_dir) {
  std::error_code ec;
  std::filesystem::remove(std::filesystem::path(source_dir) / kSourceRowFile, ec);
}

std::vector<FinishedSource> ListFinishedSources(const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::vector<FinishedSource> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out_dir, ec)) {
    std::error_code e2;
    if (!e.is_directory(e2)) continue;
    const fs::path rec = e.path() / kSourceRowFile;
    if (!fs::is_regular_file(rec, e2)) continue;
    const std::vector<SummaryRow> rows = ReadSummaryCsv(rec.string());
    if (rows.size() != 1) {
      throw Error(rec.string() + ": expected one row, got " + std::to_string(rows.size()));
    }
    out.push_back({e.path().string(), rows[0]});
  }
  std::sort(out.begin(), out.end(), [](const FinishedSource& a, const FinishedSource& b) {
    return a.row.video < b.row.video;
  });
  return out;
}

std::vector<SummaryRow> CollectSummaries(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  // video -> (row, the file it came from)
  std::map<std::string, std::pair<SummaryRow, std::string>> by_video;
  auto add = [&](const SummaryRow& r, const std::string& from) {
    auto [it, inserted] = by_video.emplace(r.video, std::make_pair(r, from));
    if (!inserted)
      throw Error(from + ": video \"" + r.video + "\" is also in " + it->second.second);
  };
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(p, ec)) {
        const std::string name = e.path().filename().string();
        if (e.is_regular_file() &&
            (name == "summary.csv" || name == kSourceRowFile ||
             (name.rfind("summary-shard-", 0) == 0 && e.path().extension() == ".csv"))) {
          found.push_back(e.path().string());
        }
      }
      std::sort(found.begin(), found.end());
      const std::vector<FinishedSource> finished = ListFinishedSources(p);
      if (found.empty() && finished.empty()) {
        throw Error(p + ": no finished source here (no summary.csv, summary-shard-*.csv or " +
                    "*/" + kSourceRowFile + ")");
      }
      // A finished source's own row is the newest word on it: it replaces
      // what the folder's summary files say about the same video.
      std::map<std::string, std::string> own;
      for (const FinishedSource& s : finished) {
        own[s.row.video] = (fs::path(s.dir) / kSourceRowFile).string();
      }
      std::map<std::string, std::pair<SummaryRow, std::string>> folder;
      for (const std::string& f : found) {
        for (const SummaryRow& r : ReadSummaryCsv(f)) {
          if (own.count(r.video)) continue;
          auto [it, inserted] = folder.emplace(r.video, std::make_pair(r, f));
          if (!inserted) {
            throw Error(f + ": video \"" + r.video + "\" is also in " + it->second.second);
          }
        }
      }
      for (const FinishedSource& s : finished)
        folder.emplace(s.row.video, std::make_pair(s.row, own[s.row.video]));
      for (const auto& [video, rf] : folder) add(rf.first, rf.second);
    } else if (fs::is_regular_file(p, ec)) {
      for (const SummaryRow& r : ReadSummaryCsv(p)) add(r, p);
    } else {
      throw Error(p + ": no such file or folder");
    }
  }
  std::vector<SummaryRow> rows;
  for (auto& [video, rf] : by_video) rows.push_back(rf.first);
  return rows;
}

std::vector<std::string> SummaryInputs(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (!fs::is_directory(p, ec)) {
      files.push_back(p);
      continue;
    }
    for (const auto& e : fs::directory_iterator(p, ec)) {
      const std::string name = e.path().filename().string();
      if (name == "summary.csv" || name == kSourceRowFile ||
          (name.rfind("summary-shard-", 0) == 0 && e.path().extension() == ".csv")) {
        files.push_back(e.path().string());
      }
      std::error_code e2;
      if (e.is_directory(e2) && fs::is_regular_file(e.path() / kSourceRowFile, e2)) {
        files.push_back((e.path() / kSourceRowFile).string());
      }
    }
  }
  return files;
}

SummaryStats ComputeStats(const std::vector<SummaryRow>& rows) {
  SummaryStats s;
  for (const SummaryRow& r : rows) {
    ++s.sources;
    if (IsSuccess(r.capture_type)) {
      ++s.success;
      s.mean_frame_success += r.frame;
      s.mean_w_success += r.bbox_w;
      s.mean_h_success += r.bbox_h;
      s.mean_conf_success += r.det_conf;
    } else if (IsTimeout(r.capture_type)) {
      ++s.timeout;
      s.mean_frame_timeout += r.frame;
      s.mean_w_timeout += r.bbox_w;
      s.mean_h_timeout += r.bbox_h;
      s.mean_conf_timeout += r.det_conf;
    } else {
      ++s.none;
    }
  }
  if (s.success) {
    s.mean_frame_success /= s.success;
    s.mean_w_success /= s.success;
    s.mean_h_success /= s.success;
    s.mean_conf_success /= s.success;
  }
  if (s.timeout) {
    s.mean_frame_timeout /= s.timeout;
    s.mean_w_timeout /= s.timeout;
    s.mean_h_timeout /= s.timeout;
    s.mean_conf_timeout /= s.timeout;
  }
  s.success_rate = s.sources ? static_cast<double>(s.success) / s.sources : 0;
  return s;
}

std::string FormatSummary(const std::vector<SummaryRow>& rows) {
  size_t wv = 5;
  for (const auto& r : rows) wv = std::max(wv, r.video.size());
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-*s %7s  %-20s %8s %8s %8s\n", static_cast<int>(wv), "video",
                "frame", "capture_type", "bbox_w", "bbox_h", "det_conf");
  out += buf;
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "%-*s %7lld  %-20s %8.1f %8.1f %8.3f\n", static_cast<int>(wv),
                  r.video.c_str(), static_cast<long long>(r.frame), r.capture_type.c_str(),
                  r.bbox_w, r.bbox_h, r.det_conf);
    out += buf;
  }
  const SummaryStats s = ComputeStats(rows);
  out += "\n";
  std::snprintf(buf, sizeof buf,
                "success rate: %d of %d sources (%.1f %%) reached a ratio/abs capture; "
                "%d timed out, %d never captured\n",
                s.success, s.sources, 100.0 * s.success_rate, s.timeout, s.none);
  out += buf;
  auto pair = [&](const char* what, int ns, int nt, const std::string& a, const std::string& b) {
    out +=
        std::string(what) + ": success " + (ns ? a : "-") + " vs timeout " + (nt ? b : "-") + "\n";
  };
  pair("mean capture frame", s.success, s.timeout, FormatNumber("%.1f", s.mean_frame_success),
       FormatNumber("%.1f", s.mean_frame_timeout));
  pair(
      "mean box", s.success, s.timeout,
      FormatNumber("%.1f", s.mean_w_success) + "x" + FormatNumber("%.1f", s.mean_h_success) + " px",
      FormatNumber("%.1f", s.mean_w_timeout) + "x" + FormatNumber("%.1f", s.mean_h_timeout) +
          " px");
  pair("mean detector confidence", s.success, s.timeout, FormatNumber("%.2f", s.mean_conf_success),
       FormatNumber("%.2f", s.mean_conf_timeout));
  for (const auto& r : rows) {
    if (!IsDamaged(r)) continue;
    std::snprintf(buf, sizeof buf,
                  "damaged video: %s: decoded %lld of the %lld frames it declares\n",
                  r.video.c_str(), static_cast<long long>(r.frames_decoded),
                  static_cast<long long>(r.frames_expected));
    out += buf;
  }
  return out;
}

}  // namespace doac
