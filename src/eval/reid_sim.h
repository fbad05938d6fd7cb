// Re-identification measured end to end in the simulator: a gallery built
// from the captures of one mission over a population (sim.population_seed),
// and the captures of another mission (another episode seed, the same
// population) identified against it with the identify library (RootSIFT,
// LNBNN, RANSAC; identify/matcher.h), each judged by the ground truth.
//
//   ReidGallery g(GalleryCaptures(orbit_mission), IdentifyConfig{});
//   ReidMetrics m = g.Evaluate(QueryCaptures(other_mission));
//
// The gallery is what a curated reference would hold: the usable captures
// (sim/usable.h), labelled with the true individual and the true flank. A
// query carries what the drone knows, the flank its perception reported;
// the truth only scores it. A query whose individual has no photo of its
// flank group in the gallery cannot be found: it counts in the totals but
// not in the rank-1 accuracies.
#ifndef DOAC_EVAL_REID_SIM_H_
#define DOAC_EVAL_REID_SIM_H_

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "eval/montecarlo.h"
#include "eval/sim_mission.h"
#include "identify/gallery.h"
#include "identify/identify.h"

namespace doac {

// One capture as a photo for re-ID, with its truth.
struct ReidCapture {
  Photo photo;  // individual "animal-<id>"; the written frame and the controller's box
  int animal_id = -1;
  bool usable = false;
  double flank_off_deg = 0;  // | |relative azimuth| - 90 |: 0 = square on the flank
  double box_px = 0;         // the true box's smaller side
};

// A mission's captures of an animal that were written to disk, as gallery
// photos (usable only, true flank) or queries (all, reported flank).
std::vector<ReidCapture> GalleryCaptures(const SimEpisodeResult& r);
std::vector<ReidCapture> QueryCaptures(const SimEpisodeResult& r);

struct ReidQuery {
  ReidCapture capture;
  bool in_gallery = false;  // its individual has a photo of a comparable flank there
  std::string rank1;        // the best gallery individual ("" when none)
  bool correct = false;     // rank1 is the truth
  bool verified = false;    // rank 1 passed the spatial check (min_inliers)
  double score = 0;
  int inliers = 0;
  bool identified() const { return correct && verified; }
};

struct ReidMetrics {
  int gallery_photos = 0, gallery_individuals = 0;
  int queries = 0, in_gallery = 0, correct = 0, identified = 0;
  int usable = 0, usable_in_gallery = 0, usable_correct = 0, usable_identified = 0;
  int wrong_verified = 0;          // verified at rank 1, but another individual
  int individuals_identified = 0;  // distinct individuals with an identified capture
  std::vector<ReidQuery> rows;
  // Rank-1 accuracy (closed set: the best individual is the truth) over the
  // queries whose individual is in the gallery; -1 without any.
  double Rank1() const { return in_gallery ? static_cast<double>(correct) / in_gallery : -1; }
  double UsableRank1() const {
    return usable_in_gallery ? static_cast<double>(usable_correct) / usable_in_gallery : -1;
  }
};

class ReidGallery {
 public:
  // Extracts the features of every photo (throws doac::Error naming a photo
  // that cannot be read). An empty gallery is allowed: nothing is found.
  ReidGallery(std::vector<ReidCapture> photos, const IdentifyConfig& cfg);
  ReidMetrics Evaluate(const std::vector<ReidCapture>& queries) const;
  int photos() const { return static_cast<int>(photos_.size()); }

 private:
  std::vector<ReidCapture> photos_;
  IdentifyConfig cfg_;
  std::unique_ptr<Gallery> gallery_;
};

// A controlled sweep of views for the flank-angle / box-size study: every
// individual and flank the gallery holds, photographed alone in the world of
// episode `seed` (so elsewhere and heading otherwise than in the gallery),
// with the mission's camera, `off_deg` from square on the flank (a random
// extra within the 7.5 degree bin; toward the head or the tail at random) and at the distance that
// makes the true box's smaller side `box_px` (ditto within 100 px), from 32 degrees above; each
// frame written as JPEG (quality 95) into `dir`. Deterministic in seed.
struct ReidSweep {
  std::vector<double> off_deg = {0, 7.5, 15, 22.5, 30, 37.5, 45, 52.5};
  std::vector<double> box_px = {200, 300, 400, 500, 600, 700, 800};
  double depression_deg = 32;  // the missions' captures: mostly 30-35
};
std::vector<ReidCapture> SweepCaptures(const Json& config, uint64_t seed,
                                       const std::vector<ReidCapture>& gallery,
                                       const ReidSweep& sweep, const std::string& dir);

// The aggregate row's re-ID fields over one or more flights' metrics.
SimReid SummarizeReid(const std::vector<ReidMetrics>& flights);

// How identification depends on the view: queries in the gallery binned by
// flank offset (7.5 degree bins) and by box size (100 px bins), the share
// identified (rank 1, verified) per bin, as Markdown tables.
std::string ReidBinsMarkdown(const std::vector<ReidQuery>& rows);
// One row per query: policy, capture, truth and result.
std::string ReidCsvHeader();
std::string ReidCsvRows(const std::string& policy, const std::vector<ReidQuery>& rows);

}  // namespace doac

#endif  // DOAC_EVAL_REID_SIM_H_
