#include "identify/gallery.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.h"

namespace doac {

Gallery::Gallery(GalleryConfig cfg) : cfg_(cfg) {}

void Gallery::Add(GalleryPhoto photo) {
  if (built_) throw Error("gallery: Add after Build");
  photos_.push_back(std::move(photo));
}

void Gallery::Build() {
  for (size_t p = 0; p < photos_.size(); ++p) {
    const Features& f = photos_[p].features;
    Index& ix = index_[static_cast<int>(photos_[p].flank)];
    ix.data.push_back(f.descriptors);
    for (int k = 0; k < f.size(); ++k) {
      ix.photo.push_back(static_cast<int>(p));
      ix.kp.push_back(k);
    }
  }
  // FLANN's randomised trees draw from the thread's cv::RNG: a fixed seed
  // gives the same trees, and the same answers, on every run.
  const cv::RNG caller_rng = cv::theRNG();
  cv::theRNG() = cv::RNG(0x1d3a7);
  for (Index& ix : index_) {
    if (ix.data.rows == 0) continue;
    ix.flann = std::make_unique<cv::flann::Index>(
        ix.data, cv::flann::KDTreeIndexParams(cfg_.kd_trees), cvflann::FLANN_DIST_L2);
  }
  cv::theRNG() = caller_rng;
  built_ = true;
}

void Gallery::Search(FlankGroup g, const cv::Mat& descriptors, int k,
                     std::vector<std::vector<Neighbour>>* hits) const {
  if (!built_) throw Error("gallery: Search before Build");
  hits->assign(descriptors.rows, {});
  const Index& ix = index_[static_cast<int>(g)];
  const int n = std::min(k, ix.data.rows);
  if (n <= 0 || descriptors.rows == 0) return;
  cv::Mat idx(descriptors.rows, n, CV_32S), dist(descriptors.rows, n, CV_32F);
  ix.flann->knnSearch(descriptors, idx, dist, n, cv::flann::SearchParams(cfg_.checks));
  for (int r = 0; r < descriptors.rows; ++r) {
    std::vector<Neighbour>& out = (*hits)[r];
    out.reserve(n);
    for (int j = 0; j < n; ++j) {
      const int row = idx.at<int>(r, j);
      if (row < 0 || row >= ix.data.rows) continue;  // FLANN found fewer
      // FLANN's L2 is the squared distance.
      out.push_back({ix.photo[row], ix.kp[row], std::sqrt(std::max(0.f, dist.at<float>(r, j)))});
    }
  }
}

int Gallery::individuals() const {
  std::set<std::string> s;
  for (const GalleryPhoto& p : photos_) s.insert(p.individual);
  return static_cast<int>(s.size());
}

int Gallery::descriptors(FlankGroup g) const { return index_[static_cast<int>(g)].data.rows; }

}  // namespace doac
