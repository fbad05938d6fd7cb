// Monte Carlo over seeds: many headless episodes of one policy (or all of
// them on the same seeds), spread over worker threads, and their aggregate.
// Episode i uses seed `seed + i`, whatever the number of jobs, so results are
// identical for --jobs 1 and --jobs 8.
#ifndef DOAC_EVAL_MONTECARLO_H_
#define DOAC_EVAL_MONTECARLO_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/config.h"
#include "eval/sim_mission.h"

namespace doac {

// Re-identification end to end (doac sim --reid, eval/reid_sim.h): the
// captures of the policy's flights identified against a gallery from
// another mission over the same population. Rates are -1 when undefined.
struct SimReid {
  bool measured = false;
  int flights = 0;
  int gallery_photos = 0, gallery_individuals = 0;
  int queries = 0, in_gallery = 0;  // captures of an animal; of those, findable
  int usable = 0, usable_in_gallery = 0;
  double rank1 = -1, usable_rank1 = -1;  // closed set, over the findable ones
  // Right individual at rank 1 and verified (above the matcher's threshold).
  double identified_share = -1, usable_identified_share = -1;
  double identified_per_flight = 0;  // distinct individuals identified, per flight
  int wrong_verified = 0;            // verified rank-1 matches to the wrong individual
};

struct SimAggregate {
  std::string policy;
  int episodes = 0;
  double sim_seconds = 0;   // total flight time
  double wall_seconds = 0;  // elapsed for the whole batch
  double cpu_seconds = 0;   // sum of per-episode thread CPU time
  int captures = 0, usable_captures = 0, distinct_usable = 0;
  double usable_captures_per_min = 0;  // total usable / total flight minutes
  double distinct_usable_per_min = 0;
  double capture_precision = -1;       // usable / captures; -1 without captures
  double time_to_first_usable_s = -1;  // median over episodes with one; -1: none
  int episodes_with_usable = 0;
  double min_distance_m = 0;  // the closest approach in any episode
  double mean_min_distance_m = 0;
  int flight_responses = 0;
  int standoff_violations = 0, geofence_violations = 0;
  double mean_distance_flown_m = 0;
  // Re-identification: individuals with a usable left / right flank, with
  // both (per flight minute too), and the animal-position error over every
  // capture with a position (median, 90th percentile; -1 without one).
  int usable_left = 0, usable_right = 0, both_flanks_usable = 0;
  double both_flanks_usable_per_min = 0;
  int positions = 0;
  double position_error_median_m = -1, position_error_p90_m = -1;
  // Herd coverage: individuals with both flanks usable per flight, that
  // over the herd size (mean of episodes), the median times until half and
  // all of the herd were covered (over the episodes that got there; -1:
  // none did) and how many did, flight responses per flight, back-offs.
  double both_flanks_per_flight = 0;
  double herd_coverage = 0;
  double time_to_half_herd_s = -1, time_to_whole_herd_s = -1;
  int episodes_half_herd = 0, episodes_whole_herd = 0;
  double flight_responses_per_flight = 0;
  int backoffs = 0;
  // Roster individuals per flight (the true herd size is herd_size; -1
  // where no episode kept a roster), appearance questions and verdicts.
  double roster_individuals_per_flight = -1;
  int appearance_questions = 0, appearance_verdicts = 0;
  double appearance_worker_s = 0, appearance_max_question_ms = 0;  // sum; the slowest
  int appearance_merges = 0, appearance_wrong_merges = 0;          // by the truth of their captures
  SimReid reid;
  double speedup() const { return cpu_seconds > 0 ? sim_seconds / cpu_seconds : 0; }
};

SimAggregate Aggregate(const std::vector<SimEpisodeMetrics>& eps);

// The most episodes one RunMonteCarlo call takes (--episodes).
inline constexpr int kMaxEpisodes = 1000000;

// Runs `episodes` episodes of `policy` (seeds seed..seed+episodes-1) on
// `jobs` threads. Rethrows the first episode's doac::Error. Throws
// doac::Error naming --episodes for more than kMaxEpisodes.
std::vector<SimEpisodeMetrics> RunMonteCarlo(const Json& config, const std::string& policy,
                                             uint64_t seed, int episodes, int jobs);

// The --json object: usable_captures_per_min, distinct_usable_per_min,
// capture_precision, time_to_first_usable_s, min_distance_m,
// flight_responses, standoff_violations, geofence_violations, sim_seconds,
// wall_seconds, both_flanks_usable_per_min, usable_left, usable_right,
// both_flanks_usable, position_error_median_m, position_error_p90_m (null
// where undefined), plus a few extras; "reid" (an object) when measured.
Json AggregateJson(const SimAggregate& a);

// A fixed-width text table, one row per policy (what --compare prints).
std::string CompareTable(const std::vector<SimAggregate>& rows);
// The same as a Markdown table.
std::string CompareMarkdown(const std::vector<SimAggregate>& rows);

}  // namespace doac

#endif  // DOAC_EVAL_MONTECARLO_H_
