#include "eval/summary.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"

namespace doac {
namespace {

constexpr const char* kHeader = "video,frame,capture_type,bbox_w,bbox_h,det_conf";

std::string Quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

std::string Fmt(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

bool IsSuccess(const std::string& t) { return t == "ratio_threshold" || t == "abs_500x500"; }
bool IsTimeout(const std::string& t) { return t == "timeout_best_effort"; }

std::string SummaryCsv(const std::vector<SummaryRow>& rows) {
  std::string s = std::string(kHeader) + "\n";
  for (const SummaryRow& r : rows) {
    s += Quote(r.video) + "," + std::to_string(r.frame) + "," + Quote(r.capture_type) + "," +
         Fmt("%.1f", r.bbox_w) + "," + Fmt("%.1f", r.bbox_h) + "," + Fmt("%.4f", r.det_conf) + "\n";
  }
  return s;
}

void WriteSummaryCsv(const std::string& path, const std::vector<SummaryRow>& rows) {
  WriteFileAtomic(path, SummaryCsv(rows));
}

std::vector<SummaryRow> ReadSummaryCsv(const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::string line;
  int line_no = 0;
  std::vector<SummaryRow> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = path + ":" + std::to_string(line_no);
    if (line_no == 1) {
      if (line != kHeader)
        throw Error(where + ": not a summary.csv (expected \"" + kHeader + "\")");
      continue;
    }
    if (line.empty()) continue;
    const auto f = SplitCsvLine(line);
    if (f.size() != 6) {
      throw Error(where + ": expected 6 fields, got " + std::to_string(f.size()));
    }
    SummaryRow r;
    r.video = f[0];
    r.frame = static_cast<int64_t>(ParseCsvNumber(f[1], where));
    r.capture_type = f[2];
    r.bbox_w = ParseCsvNumber(f[3], where);
    r.bbox_h = ParseCsvNumber(f[4], where);
    r.det_conf = ParseCsvNumber(f[5], where);
    rows.push_back(r);
  }
  if (line_no == 0) throw Error(path + ": empty file (not a summary.csv)");
  return rows;
}

std::vector<SummaryRow> CollectSummaries(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(p, ec)) {
        const std::string name = e.path().filename().string();
        if (e.is_regular_file() &&
            (name == "summary.csv" ||
             (name.rfind("summary-shard-", 0) == 0 && e.path().extension() == ".csv"))) {
          found.push_back(e.path().string());
        }
      }
      if (found.empty()) throw Error(p + ": no summary.csv or summary-shard-*.csv in this folder");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(p, ec)) {
      files.push_back(p);
    } else {
      throw Error(p + ": no such file or folder");
    }
  }
  std::map<std::string, std::pair<SummaryRow, std::string>> by_video;
  for (const std::string& f : files) {
    for (const SummaryRow& r : ReadSummaryCsv(f)) {
      auto [it, inserted] = by_video.emplace(r.video, std::make_pair(r, f));
      if (!inserted) {
        throw Error(f + ": video \"" + r.video + "\" is also in " + it->second.second);
      }
    }
  }
  std::vector<SummaryRow> rows;
  for (auto& [video, rf] : by_video) rows.push_back(rf.first);
  return rows;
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
  pair("mean capture frame", s.success, s.timeout, Fmt("%.1f", s.mean_frame_success),
       Fmt("%.1f", s.mean_frame_timeout));
  pair("mean box", s.success, s.timeout,
       Fmt("%.1f", s.mean_w_success) + "x" + Fmt("%.1f", s.mean_h_success) + " px",
       Fmt("%.1f", s.mean_w_timeout) + "x" + Fmt("%.1f", s.mean_h_timeout) + " px");
  pair("mean detector confidence", s.success, s.timeout, Fmt("%.2f", s.mean_conf_success),
       Fmt("%.2f", s.mean_conf_timeout));
  return out;
}

}  // namespace doac
