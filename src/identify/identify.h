// `doac identify`: every query photo against a gallery of known individuals,
// the query's own individuals merged where they are one animal, and the two
// tables that say so (docs/identify.md).
//
//   matches.csv      per query photo, its top k gallery individuals
//   individuals.csv  per merged query individual, the gallery individual it
//                    is tied to (empty: not in the gallery) and the evidence
//
// Query individuals are merged with a union-find over verified query-query
// matches: each query photo is matched against all the other query
// individuals' photos (its own left out), and every verified match joins the
// two. A merged individual is tied to the gallery individual that most of its
// photos match, verified, at rank 1 (ties: the higher summed score).
#ifndef DOAC_IDENTIFY_IDENTIFY_H_
#define DOAC_IDENTIFY_IDENTIFY_H_

#include <string>
#include <vector>

#include "identify/embedding_match.h"
#include "identify/matcher.h"
#include "identify/photos.h"

namespace doac {

struct IdentifyConfig {
  FeatureConfig features;
  GalleryConfig gallery;
  MatcherConfig matcher;
  int top_k = 5;  // rows per query photo in matches.csv
  // With embedding.model: appearance embeddings instead of keypoints
  // (identify/embedding_match.h), for the gallery and the query-query merge.
  EmbeddingConfig embedding;
};

struct MatchRow {
  std::string query, query_individual;
  FlankGroup flank = FlankGroup::kAny;
  int rank = 0;  // 1 = best
  Match match;
  std::string gallery_photo;  // the photo that verified it; "" when none did
};

struct MergedIndividual {
  std::string id;                    // its smallest member
  std::vector<std::string> members;  // query individual keys, sorted
  int photos = 0;
  std::string gallery_individual;  // "" when no photo matched, verified
  int supporting = 0;              // photos that matched it at rank 1, verified
  double best_score = 0;
  int best_inliers = 0;
  std::string evidence;  // one line, in words
};

struct IdentifyResult {
  std::vector<MatchRow> matches;
  std::vector<MergedIndividual> individuals;
  int gallery_photos = 0, gallery_individuals = 0;
};

// Decodes every photo (throws doac::Error naming a damaged image), then
// matches. `queries` and `gallery` must not be empty. With an embedding
// model the model is loaded first (doac::Error naming it when refused).
IdentifyResult IdentifyPhotos(const std::vector<Photo>& queries, const std::vector<Photo>& gallery,
                              const IdentifyConfig& cfg);

// The RootSIFT features of one photo; throws doac::Error naming its file
// when it cannot be decoded.
Features PhotoFeatures(const Photo& p, const FeatureConfig& cfg);

// matches.csv and individuals.csv as text.
std::string MatchesCsv(const IdentifyResult& r);
std::string IndividualsCsv(const IdentifyResult& r);

// Writes both tables into `out_dir` (created; an existing non-empty folder is
// an error): assembled beside it and renamed into place, so the folder is
// complete or absent.
void WriteIdentifyResult(const IdentifyResult& r, const std::string& out_dir);

}  // namespace doac

#endif  // DOAC_IDENTIFY_IDENTIFY_H_
