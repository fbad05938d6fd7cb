#include "eval/report.h"

#include <cstdio>

#include "core/atomic_file.h"

namespace doac {
namespace {

std::string F(double v, int p) {
  if (v < 0) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", p, v);
  return b;
}

std::string Header(const SimReportInput& in) {
  return "Scenario `" + in.scenario + "`, first seed " + std::to_string(in.seed) +
         ", config digest `" + in.config_digest + "`.\n";
}

const char* kGlossary =
    "usable/min: captures that are usable for re-ID (true flank within 22.5 deg, box >= "
    "criterion, not occluded, not cut by the frame edge, camera depression <= 45 deg) per flight "
    "minute; distinct/min: individuals with at least one usable capture per flight minute; "
    "precision: usable / all captures; first_usable_s: median time to the first usable capture; "
    "min_dist_m: closest horizontal approach to any animal; flights: flight responses caused; "
    "standoff_viol / geofence_viol: entries closer than safety.min_standoff_m / beyond "
    "safety.geofence_radius_m (ground truth); both_flanks/min: individuals with a usable capture "
    "of both flanks per flight minute; left/right: individuals with a usable left / right flank; "
    "pos_err_m p50/p90: distance from each capture's animal position (ray through the box's "
    "bottom centre to the ground) to where the animal stood, median / 90th percentile; "
    "reid_* (with --reid): the flight's captures identified against a gallery from another "
    "mission over the same population (reid.md), rank-1 accuracy of the captures whose "
    "individual is in the gallery, all / usable, the share identified (right individual at "
    "rank 1, verified), individuals identified per flight, and verified wrong matches.\n";

}  // namespace

std::string SimReportMarkdown(const SimReportInput& in) {
  std::string s = "# doac sim report\n\n" + Header(in) + "\n## Metrics\n\n" +
                  CompareMarkdown(in.rows) + "\n" + kGlossary + "\n";
  if (in.has_trajectory) s += "## Trajectory\n\n![trajectory](trajectory.png)\n\n";
  if (in.shown) {
    const SimEpisodeMetrics& m = in.shown->metrics;
    s += "## Mission with outputs (policy " + m.policy + ", seed " + std::to_string(m.seed) +
         ")\n\n" + F(m.sim_seconds, 1) + " s flown, " + F(m.distance_flown_m, 0) + " m, " +
         std::to_string(m.captures) + " captures, " + std::to_string(m.usable_captures) +
         " usable, " + std::to_string(m.flight_responses) +
         " flight responses. Files: "
         "`captures/`, `captures_truth.csv`, `events.csv`.\n\n";
    if (!in.shown->captures.empty()) {
      s += "| t (s) | frame | reason | animal | usable | why not | reported | true pose | "
           "true box | depression |\n|---|---|---|---|---|---|---|---|---|---|\n";
      size_t n = 0;
      for (const SimCapture& c : in.shown->captures) {
        if (++n > 50) break;
        s += "| " + F(c.t, 2) + " | " + std::to_string(c.frame_idx) + " | " + c.reason + " | " +
             std::to_string(c.animal_id) + " | " + (c.usable ? "yes" : "no") + " | " + c.why +
             " | " + PoseName(c.reported_pose) + " | " +
             (c.animal_id >= 0 ? PoseName(c.true_pose) : "-") + " | " + F(c.true_box.w(), 0) + "x" +
             F(c.true_box.h(), 0) + " | " + F(c.depression_deg, 1) + " |\n";
      }
      if (in.shown->captures.size() > 50)
        s += "\n(first 50 of " + std::to_string(in.shown->captures.size()) + ")\n";
    }
  }
  return s;
}

std::string SimReportHtml(const SimReportInput& in) {
  std::string s =
      "<!doctype html><html><head><meta charset=\"utf-8\"><title>doac sim report</title>"
      "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
      "table{border-collapse:collapse}td,th{border:1px solid #999;padding:3px 8px}"
      "</style></head><body><h1>doac sim report</h1><p>" +
      Header(in) + "</p><h2>Metrics</h2><table><tr>";
  // Reuse the Markdown table's cells.
  const std::string md = CompareMarkdown(in.rows);
  size_t line = 0, pos = 0;
  while (pos < md.size()) {
    const size_t end = md.find('\n', pos);
    const std::string row = md.substr(pos, end - pos);
    pos = end == std::string::npos ? md.size() : end + 1;
    if (line++ == 1) continue;  // the |---| line
    if (line > 1) s += "<tr>";
    size_t a = 1;
    while (a < row.size()) {
      const size_t b = row.find('|', a);
      if (b == std::string::npos) break;
      s += (line == 1 ? "<th>" : "<td>") + row.substr(a, b - a) + (line == 1 ? "</th>" : "</td>");
      a = b + 1;
    }
    s += "</tr>";
  }
  s += std::string("</table><p>") + kGlossary + "</p>";
  if (in.has_trajectory) s += "<h2>Trajectory</h2><img src=\"trajectory.png\" width=\"800\">";
  s += "<p>Captures: <code>captures/</code>, ground truth: <code>captures_truth.csv</code>, "
       "log: <code>events.csv</code>.</p></body></html>\n";
  return s;
}

void WriteSimReport(const std::string& dir, const SimReportInput& in) {
  WriteFileAtomic(dir + "/report.md", SimReportMarkdown(in));
  WriteFileAtomic(dir + "/report.html", SimReportHtml(in));
}

}  // namespace doac
