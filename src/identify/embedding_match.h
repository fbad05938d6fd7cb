// Identifying by appearance embeddings instead of keypoints (`doac identify
// --model M.torchscript`): each photo's crop through the embedding model
// (perception/embedder.h, e.g. an exported MegaDescriptor), L2-normalised;
// an individual's similarity to a query is the best cosine similarity of its
// photos of a comparable flank group (identify/flank_group.h: a left flank
// is never compared with a right one). A match counts (`verified`) at
// min_similarity or more; its score is the similarity clamped to [0, 1],
// its lnbnn field holds the raw similarity and inliers stay 0.
#ifndef DOAC_IDENTIFY_EMBEDDING_MATCH_H_
#define DOAC_IDENTIFY_EMBEDDING_MATCH_H_

#include <string>
#include <vector>

#include "identify/matcher.h"
#include "identify/photos.h"
#include "perception/embedder.h"

namespace doac {

struct EmbeddingConfig {
  std::string model;            // "" = keypoints (RootSIFT) instead
  double min_similarity = 0.5;  // cosine a match needs
  EmbedderOptions embedder;
};

// The embedding of every photo (decoded, cut to its box). Throws
// doac::Error naming a photo that cannot be decoded, or the model file.
std::vector<std::vector<float>> EmbedPhotos(Embedder* model, const std::vector<Photo>& photos);

// The `top_k` best individuals of `gallery` for query embedding `q` of
// flank group `flank`, best first; `exclude` is left out.
std::vector<Match> IdentifyByEmbedding(const std::vector<Photo>& gallery,
                                       const std::vector<std::vector<float>>& embeddings,
                                       const std::vector<float>& q, FlankGroup flank,
                                       double min_similarity, int top_k,
                                       const std::string& exclude = "");

}  // namespace doac

#endif  // DOAC_IDENTIFY_EMBEDDING_MATCH_H_
