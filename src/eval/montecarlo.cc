#include "eval/montecarlo.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "core/error.h"

namespace doac {
namespace {

// The q-quantile (0..1) of `v` by linear interpolation; -1 when empty.
double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

std::string Num(double v, int prec) {
  if (v < 0) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

struct Column {
  const char* name;
  std::string (*get)(const SimAggregate&);
};

const std::vector<Column>& Columns() {
  static const std::vector<Column> cols = {
      {"policy", [](const SimAggregate& a) { return a.policy; }},
      {"episodes", [](const SimAggregate& a) { return std::to_string(a.episodes); }},
      {"usable/min", [](const SimAggregate& a) { return Num(a.usable_captures_per_min, 3); }},
      {"distinct/min", [](const SimAggregate& a) { return Num(a.distinct_usable_per_min, 3); }},
      {"precision", [](const SimAggregate& a) { return Num(a.capture_precision, 3); }},
      {"captures", [](const SimAggregate& a) { return std::to_string(a.captures); }},
      {"first_usable_s", [](const SimAggregate& a) { return Num(a.time_to_first_usable_s, 1); }},
      {"eps_with_usable",
       [](const SimAggregate& a) { return std::to_string(a.episodes_with_usable); }},
      {"min_dist_m", [](const SimAggregate& a) { return Num(a.min_distance_m, 1); }},
      {"flights", [](const SimAggregate& a) { return std::to_string(a.flight_responses); }},
      {"standoff_viol",
       [](const SimAggregate& a) { return std::to_string(a.standoff_violations); }},
      {"geofence_viol",
       [](const SimAggregate& a) { return std::to_string(a.geofence_violations); }},
      {"flown_m/ep", [](const SimAggregate& a) { return Num(a.mean_distance_flown_m, 0); }},
      {"both_flanks/flight",
       [](const SimAggregate& a) { return Num(a.both_flanks_per_flight, 2); }},
      {"coverage", [](const SimAggregate& a) { return Num(a.herd_coverage, 3); }},
      {"half_herd_s", [](const SimAggregate& a) { return Num(a.time_to_half_herd_s, 0); }},
      {"whole_herd_s", [](const SimAggregate& a) { return Num(a.time_to_whole_herd_s, 0); }},
      {"flights/flight",
       [](const SimAggregate& a) { return Num(a.flight_responses_per_flight, 2); }},
      {"backoffs", [](const SimAggregate& a) { return std::to_string(a.backoffs); }},
      {"both_flanks/min",
       [](const SimAggregate& a) { return Num(a.both_flanks_usable_per_min, 3); }},
      {"left/right",
       [](const SimAggregate& a) {
         return std::to_string(a.usable_left) + "/" + std::to_string(a.usable_right);
       }},
      {"pos_err_m p50/p90",
       [](const SimAggregate& a) {
         return Num(a.position_error_median_m, 1) + "/" + Num(a.position_error_p90_m, 1);
       }},
  };
  return cols;
}

// The re-ID columns, shown when some row measured re-ID.
std::vector<Column> ColumnsFor(const std::vector<SimAggregate>& rows) {
  std::vector<Column> cols = Columns();
  bool reid = false;
  for (const SimAggregate& r : rows) reid = reid || r.reid.measured;
  if (!reid) return cols;
  cols.push_back({"reid_rank1 all/usable", [](const SimAggregate& a) {
                    if (!a.reid.measured) return std::string("-");
                    return Num(a.reid.rank1, 3) + "/" + Num(a.reid.usable_rank1, 3);
                  }});
  cols.push_back({"reid_identified all/usable", [](const SimAggregate& a) {
                    if (!a.reid.measured) return std::string("-");
                    return Num(a.reid.identified_share, 3) + "/" +
                           Num(a.reid.usable_identified_share, 3);
                  }});
  cols.push_back({"reid_ids/flight", [](const SimAggregate& a) {
                    return a.reid.measured ? Num(a.reid.identified_per_flight, 2)
                                           : std::string("-");
                  }});
  cols.push_back({"reid_wrong", [](const SimAggregate& a) {
                    return a.reid.measured ? std::to_string(a.reid.wrong_verified)
                                           : std::string("-");
                  }});
  return cols;
}

}  // namespace

SimAggregate Aggregate(const std::vector<SimEpisodeMetrics>& eps) {
  SimAggregate a;
  if (eps.empty()) return a;
  a.policy = eps.front().policy;
  a.episodes = static_cast<int>(eps.size());
  a.min_distance_m = 1e9;
  std::vector<double> firsts, errors, halves, wholes;
  double flown = 0, mind = 0, coverage = 0, rostered = 0, with_roster = 0;
  for (const SimEpisodeMetrics& e : eps) {
    a.sim_seconds += e.sim_seconds;
    a.cpu_seconds += e.cpu_seconds;
    a.captures += e.captures;
    a.usable_captures += e.usable_captures;
    a.distinct_usable += e.distinct_usable;
    if (e.time_to_first_usable_s >= 0) firsts.push_back(e.time_to_first_usable_s);
    a.min_distance_m = std::min(a.min_distance_m, e.min_distance_m);
    mind += e.min_distance_m;
    a.flight_responses += e.flight_responses;
    a.standoff_violations += e.standoff_violations;
    a.geofence_violations += e.geofence_violations;
    flown += e.distance_flown_m;
    a.usable_left += e.usable_left;
    a.usable_right += e.usable_right;
    a.both_flanks_usable += e.both_flanks_usable;
    errors.insert(errors.end(), e.position_errors_m.begin(), e.position_errors_m.end());
    if (e.herd_size > 0) coverage += static_cast<double>(e.both_flanks_usable) / e.herd_size;
    if (e.time_to_half_herd_s >= 0) halves.push_back(e.time_to_half_herd_s);
    if (e.time_to_whole_herd_s >= 0) wholes.push_back(e.time_to_whole_herd_s);
    a.backoffs += e.backoffs;
    if (e.roster_individuals >= 0) {
      rostered += e.roster_individuals;
      ++with_roster;
    }
    a.appearance_questions += e.appearance_questions;
    a.appearance_verdicts += e.appearance_verdicts;
    a.appearance_worker_s += e.appearance_worker_s;
    a.appearance_merges += e.appearance_merges;
    a.appearance_wrong_merges += e.appearance_wrong_merges;
    a.appearance_max_question_ms =
        std::max(a.appearance_max_question_ms, e.appearance_max_question_ms);
  }
  if (with_roster > 0) a.roster_individuals_per_flight = rostered / with_roster;
  const double n_eps = static_cast<double>(eps.size());
  a.both_flanks_per_flight = a.both_flanks_usable / n_eps;
  a.herd_coverage = coverage / n_eps;
  a.flight_responses_per_flight = a.flight_responses / n_eps;
  a.episodes_half_herd = static_cast<int>(halves.size());
  a.episodes_whole_herd = static_cast<int>(wholes.size());
  a.time_to_half_herd_s = Quantile(halves, 0.5);
  a.time_to_whole_herd_s = Quantile(wholes, 0.5);
  a.positions = static_cast<int>(errors.size());
  a.position_error_median_m = Quantile(errors, 0.5);
  a.position_error_p90_m = Quantile(errors, 0.9);
  const double minutes = a.sim_seconds / 60.0;
  if (minutes > 0) {
    a.usable_captures_per_min = a.usable_captures / minutes;
    a.distinct_usable_per_min = a.distinct_usable / minutes;
    a.both_flanks_usable_per_min = a.both_flanks_usable / minutes;
  }
  if (a.captures > 0) a.capture_precision = static_cast<double>(a.usable_captures) / a.captures;
  a.episodes_with_usable = static_cast<int>(firsts.size());
  if (!firsts.empty()) {
    std::sort(firsts.begin(), firsts.end());
    const size_t n = firsts.size();
    a.time_to_first_usable_s = n % 2 ? firsts[n / 2] : 0.5 * (firsts[n / 2 - 1] + firsts[n / 2]);
  }
  a.mean_min_distance_m = mind / eps.size();
  a.mean_distance_flown_m = flown / eps.size();
  return a;
}

std::vector<SimEpisodeMetrics> RunMonteCarlo(const Json& config, const std::string& policy,
                                             uint64_t seed, int episodes, int jobs) {
  if (episodes < 1) throw Error("--episodes: must be >= 1");
  if (episodes > kMaxEpisodes) {
    throw Error("--episodes " + std::to_string(episodes) + ": at most " +
                std::to_string(kMaxEpisodes) + " per run (split larger studies with --seed)");
  }
  if (jobs < 1) throw Error("--jobs: must be >= 1");
  std::vector<SimEpisodeMetrics> out(episodes);
  std::atomic<int> next{0};
  std::mutex mu;
  std::exception_ptr first_error;
  auto work = [&] {
    while (true) {
      const int i = next.fetch_add(1);
      if (i >= episodes) return;
      try {
        out[i] = RunSimEpisode({config, policy, seed + static_cast<uint64_t>(i), ""}).metrics;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!first_error) first_error = std::current_exception();
        next = episodes;  // stop handing out work
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < std::min(jobs, episodes); ++j) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
  return out;
}

Json AggregateJson(const SimAggregate& a) {
  auto opt = [](double v) { return v < 0 ? Json(nullptr) : Json(v); };
  Json j;
  j["policy"] = a.policy;
  j["episodes"] = a.episodes;
  j["usable_captures_per_min"] = a.usable_captures_per_min;
  j["distinct_usable_per_min"] = a.distinct_usable_per_min;
  j["capture_precision"] = opt(a.capture_precision);
  j["time_to_first_usable_s"] = opt(a.time_to_first_usable_s);
  j["min_distance_m"] = a.episodes ? Json(a.min_distance_m) : Json(nullptr);
  j["flight_responses"] = a.flight_responses;
  j["standoff_violations"] = a.standoff_violations;
  j["geofence_violations"] = a.geofence_violations;
  j["sim_seconds"] = a.sim_seconds;
  j["wall_seconds"] = a.wall_seconds;
  j["captures"] = a.captures;
  j["usable_captures"] = a.usable_captures;
  j["distinct_usable"] = a.distinct_usable;
  j["episodes_with_usable"] = a.episodes_with_usable;
  j["mean_distance_flown_m"] = a.mean_distance_flown_m;
  j["realtime_factor_per_core"] = a.speedup();
  j["both_flanks_usable_per_min"] = a.both_flanks_usable_per_min;
  j["both_flanks_usable"] = a.both_flanks_usable;
  j["usable_left"] = a.usable_left;
  j["usable_right"] = a.usable_right;
  j["both_flanks_per_flight"] = a.both_flanks_per_flight;
  j["herd_coverage"] = a.herd_coverage;
  j["time_to_half_herd_s"] = opt(a.time_to_half_herd_s);
  j["time_to_whole_herd_s"] = opt(a.time_to_whole_herd_s);
  j["episodes_half_herd"] = a.episodes_half_herd;
  j["episodes_whole_herd"] = a.episodes_whole_herd;
  j["flight_responses_per_flight"] = a.flight_responses_per_flight;
  j["backoffs"] = a.backoffs;
  j["roster_individuals_per_flight"] = opt(a.roster_individuals_per_flight);
  j["appearance_questions"] = a.appearance_questions;
  j["appearance_verdicts"] = a.appearance_verdicts;
  j["appearance_worker_s"] = a.appearance_worker_s;
  j["appearance_merges"] = a.appearance_merges;
  j["appearance_wrong_merges"] = a.appearance_wrong_merges;
  j["appearance_max_question_ms"] = a.appearance_max_question_ms;
  j["positions"] = a.positions;
  j["position_error_median_m"] = opt(a.position_error_median_m);
  j["position_error_p90_m"] = opt(a.position_error_p90_m);
  if (a.reid.measured) {
    const SimReid& r = a.reid;
    j["reid"] = {{"flights", r.flights},
                 {"gallery_photos", r.gallery_photos},
                 {"gallery_individuals", r.gallery_individuals},
                 {"queries", r.queries},
                 {"queries_in_gallery", r.in_gallery},
                 {"usable_queries", r.usable},
                 {"usable_queries_in_gallery", r.usable_in_gallery},
                 {"rank1_accuracy", opt(r.rank1)},
                 {"usable_rank1_accuracy", opt(r.usable_rank1)},
                 {"identified_share", opt(r.identified_share)},
                 {"usable_identified_share", opt(r.usable_identified_share)},
                 {"identified_individuals_per_flight", r.identified_per_flight},
                 {"wrong_verified", r.wrong_verified}};
  }
  return j;
}

std::string CompareTable(const std::vector<SimAggregate>& rows) {
  const auto cols = ColumnsFor(rows);
  std::vector<size_t> width(cols.size());
  for (size_t c = 0; c < cols.size(); ++c) {
    width[c] = std::string(cols[c].name).size();
    for (const auto& r : rows) width[c] = std::max(width[c], cols[c].get(r).size());
  }
  std::string s;
  auto cell = [&](const std::string& v, size_t c) {
    s += v + std::string(width[c] - v.size() + 2, ' ');
  };
  for (size_t c = 0; c < cols.size(); ++c) cell(cols[c].name, c);
  s += "\n";
  for (const auto& r : rows) {
    for (size_t c = 0; c < cols.size(); ++c) cell(cols[c].get(r), c);
    s += "\n";
  }
  return s;
}

std::string CompareMarkdown(const std::vector<SimAggregate>& rows) {
  const auto cols = ColumnsFor(rows);
  std::string s = "|";
  for (const auto& c : cols) s += std::string(" ") + c.name + " |";
  s += "\n|";
  for (size_t c = 0; c < cols.size(); ++c) s += "---|";
  s += "\n";
  for (const auto& r : rows) {
    s += "|";
    for (const auto& c : cols) s += " " + c.get(r) + " |";
    s += "\n";
  }
  return s;
}

}  // namespace doac
