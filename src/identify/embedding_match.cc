#include "identify/embedding_match.h"

#include <algorithm>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace doac {

std::vector<std::vector<float>> EmbedPhotos(Embedder* model, const std::vector<Photo>& photos) {
  std::vector<std::vector<float>> out;
  out.reserve(photos.size());
  for (const Photo& p : photos) {
    const cv::Mat img = cv::imread(p.image_path, cv::IMREAD_COLOR);
    if (img.empty()) {
      throw Error(p.image_path + ": cannot decode the image (damaged or not an image)");
    }
    const cv::Rect box = p.box.area() > 0 ? p.box & cv::Rect(0, 0, img.cols, img.rows)
                                          : cv::Rect(0, 0, img.cols, img.rows);
    if (box.area() <= 0) throw Error(p.image_path + ": the box lies outside the image");
    out.push_back(model->Embed(img(box)));
  }
  return out;
}

std::vector<Match> IdentifyByEmbedding(const std::vector<Photo>& gallery,
                                       const std::vector<std::vector<float>>& embeddings,
                                       const std::vector<float>& q, FlankGroup flank,
                                       double min_similarity, int top_k,
                                       const std::string& exclude) {
  const std::vector<FlankGroup> groups = ComparableGroups(flank);
  std::map<std::string, Match> best;
  for (size_t i = 0; i < gallery.size(); ++i) {
    const Photo& p = gallery[i];
    if (p.individual == exclude) continue;
    if (std::find(groups.begin(), groups.end(), p.flank) == groups.end()) continue;
    double s = 0;
    for (size_t k = 0; k < q.size() && k < embeddings[i].size(); ++k) s += q[k] * embeddings[i][k];
    Match& m = best[p.individual];
    if (m.photo < 0 || s > m.lnbnn) {
      m.individual = p.individual;
      m.photo = static_cast<int>(i);
      m.lnbnn = s;
    }
  }
  std::vector<Match> out;
  for (auto& [ind, m] : best) {
    m.score = std::clamp(m.lnbnn, 0.0, 1.0);
    m.verified = m.lnbnn >= min_similarity;
    out.push_back(m);
  }
  std::sort(out.begin(), out.end(), [](const Match& a, const Match& b) {
    return a.lnbnn != b.lnbnn ? a.lnbnn > b.lnbnn : a.individual < b.individual;
  });
  for (size_t k = 0; k < out.size(); ++k) {
    const double next = k + 1 < out.size() ? out[k + 1].lnbnn : (k > 0 ? out[k - 1].lnbnn : 0);
    out[k].margin = out[k].lnbnn - next;
  }
  if (static_cast<int>(out.size()) > top_k) out.resize(top_k);
  return out;
}

}  // namespace doac
