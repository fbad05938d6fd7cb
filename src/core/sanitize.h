// Perception values are checked once, where they enter doac (detector output,
// trace reader): nothing non-finite or out of range ever reaches a mission, a
// trace, a log or a capture record. What is dropped is counted and reported
// in one line per source, e.g.
//
//   run.jsonl: dropped 3 detections (2 non-finite box, 1 conf outside [0, 1])
//   and 1 pose vector (not probabilities)
//
// A detection is dropped when its box is non-finite, inverted or empty, or
// absurd (a coordinate beyond 16 frame sides or 1e5 px), its confidence is
// outside [0, 1] or its class id is negative. A pose vector whose entries are
// not probabilities (each in [0, 1], summing to 1 within 10 %) is dropped and
// the detection kept without a pose.
#ifndef DOAC_CORE_SANITIZE_H_
#define DOAC_CORE_SANITIZE_H_

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "core/types.h"

namespace doac {

class PerceptionSanitizer {
 public:
  using Log = std::function<void(const std::string&)>;
  // `origin` names the source in the report (a file, "detector model.pt");
  // `log` receives it (default: stderr).
  explicit PerceptionSanitizer(std::string origin, Log log = {});
  // Reports, when it has not yet, what was dropped.
  ~PerceptionSanitizer();
  PerceptionSanitizer(const PerceptionSanitizer&) = delete;
  PerceptionSanitizer& operator=(const PerceptionSanitizer&) = delete;

  // Removes the bad detections of one frame and the bad pose vectors of the
  // others. `width`/`height` (0 = unknown) bound what counts as absurd.
  void Clean(std::vector<Detection>* detections, int width = 0, int height = 0);
  // The reason `detection` must be dropped, or "" when it is sound (the pose
  // is not looked at).
  static std::string CheckDetection(const Detection& d, int width = 0, int height = 0);
  // True when `probs` are probabilities.
  static bool IsProbabilities(const PoseProbs& probs);

  // Counts a detection (or, with `what_dropped` = "pose vector", a pose...)
  // dropped for `reason` by a reader that checked it itself.
  void Count(const std::string& what_dropped, const std::string& reason);

  int64_t dropped() const;  // everything counted so far
  // The one-line report ("" when nothing was dropped).
  std::string Report() const;
  // Sends Report() to the log unless it is empty or was sent already.
  void ReportOnce();

 private:
  std::string origin_;
  Log log_;
  mutable std::mutex mu_;  // Clean may run on a detector and a pose thread at once
  bool reported_ = false;
  // what dropped ("detection", "pose vector", "frame time") -> reason -> count
  std::map<std::string, std::map<std::string, int64_t>> counts_;
};

// True when "YYYY-MM-DDTHH:MM:SS[.fff]" (or with ' ' / ':' separators as
// EXIF writes them) names a calendar time between 1970 and 2200.
bool IsCalendarTime(const std::string& iso);

}  // namespace doac

#endif  // DOAC_CORE_SANITIZE_H_
