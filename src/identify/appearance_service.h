// The on-board appearance check, matcher side (the mission side, which
// decides what to ask, is mission/appearance.h): a worker thread that keeps
// the crops of the flight's captures per roster individual and flank, and
// answers the controller's questions "is this new individual one of these
// earlier ones?" with the identify library (RootSIFT, LNBNN, RANSAC;
// identify/matcher.h). Left flanks are compared with left flanks only, right
// with right.
//
// Nothing here blocks the mission loop in flight: AddReference and Ask copy
// the crop and queue it (Ask refuses when max_pending questions wait), and
// Poll returns the verdicts finished so far. In the simulator
// (sim_latency_s >= 0) a verdict is handed over exactly sim_latency_s of loop
// clock after its question, waiting for the worker if it is behind (the
// simulated world does not move meanwhile), so that a run repeats.
//
//   AppearanceService svc(cfg);
//   svc.AddReference(capture.individual, capture.pose, image(box));
//   if (svc.CanAsk()) svc.Ask(query, image(query.box), now);
//   for (const AppearanceVerdict& v : svc.Poll(now)) controller->OnAppearance(v);
#ifndef DOAC_IDENTIFY_APPEARANCE_SERVICE_H_
#define DOAC_IDENTIFY_APPEARANCE_SERVICE_H_

#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>
#include <utility>
#include <vector>

#include "identify/gallery.h"
#include "identify/matcher.h"
#include "identify/root_sift.h"
#include "mission/appearance.h"

namespace doac {

struct AppearanceServiceConfig {
  AppearanceConfig check;  // limits and thresholds (mission.appearance)
  FeatureConfig features;
  MatcherConfig matcher;
  GalleryConfig gallery;
  double sim_latency_s = -1;  // >= 0: simulation, verdicts after exactly this long
};

struct AppearanceStats {
  int references = 0;       // capture crops kept
  int asked = 0;            // questions queued
  int dropped = 0;          // questions refused: max_pending were waiting
  int answered = 0;         // questions the worker finished
  int verdicts = 0;         // of those, matches that passed the thresholds
  double worker_ms = 0;     // worker time over every job
  double max_query_ms = 0;  // the slowest question
};

class AppearanceService {
 public:
  explicit AppearanceService(const AppearanceServiceConfig& cfg);
  ~AppearanceService();  // finishes the job in hand, drops the rest
  AppearanceService(const AppearanceService&) = delete;
  AppearanceService& operator=(const AppearanceService&) = delete;

  // True while `individual` has fewer than max_references crops of the side
  // `flank` shows (left or right; front and back views are never kept).
  bool WantsReference(int individual, Pose flank) const;
  // Keeps a copy of `crop` (BGR, the animal's box) as a photo of
  // `individual`'s flank; ignored when !WantsReference.
  void AddReference(int individual, Pose flank, const cv::Mat& crop);
  // True while fewer than max_pending questions wait (asked, their verdict
  // not yet handed over by Poll).
  bool CanAsk() const;
  // Queues question `q` with its crop, asked at loop time `now_s`; false
  // (dropped, counted) when !CanAsk or the crop is empty.
  bool Ask(const AppearanceQuery& q, const cv::Mat& crop, double now_s);
  // The verdicts due by loop time `now_s`, in the order asked.
  std::vector<AppearanceVerdict> Poll(double now_s);
  // Forgets every crop and question (a fresh controller numbers anew).
  void Reset();
  AppearanceStats stats() const;

 private:
  struct Reference {
    int individual = -1;
    FlankGroup group = FlankGroup::kAny;
    cv::Mat crop;  // until the worker extracted it
    Features features;
  };
  struct Job {
    int kind = 0;  // reference, question or reset
    int64_t seq = 0, epoch = 0;
    Reference ref;
    AppearanceQuery query;
    cv::Mat crop;
    double due_s = 0;
  };
  struct Done {
    int64_t seq = 0;
    double due_s = 0;
    bool has_verdict = false;
    AppearanceVerdict verdict;
  };
  void Run();
  Done Answer(const Job& job);

  AppearanceServiceConfig cfg_;
  mutable std::mutex mu_;
  std::condition_variable cv_;       // worker: a job arrived / stop
  std::condition_variable done_cv_;  // Poll: a question was answered
  std::deque<Job> jobs_;
  std::deque<Done> done_;
  std::deque<std::pair<int64_t, double>> open_;  // questions asked, not yet handed over
  std::map<std::pair<int, int>, int> kept_;      // (individual, group) -> references
  int64_t next_seq_ = 0, epoch_ = 0, answered_seq_ = -1;
  int pending_ = 0;  // questions asked, not yet handed over by Poll
  bool stop_ = false;
  AppearanceStats stats_;
  std::vector<Reference> refs_;  // the worker's
  std::thread worker_;
};

}  // namespace doac

#endif  // DOAC_IDENTIFY_APPEARANCE_SERVICE_H_
