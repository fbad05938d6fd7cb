// The photos of known individuals, searchable by descriptor. Per flank group
// (identify/flank_group.h) one approximate nearest-neighbour index (FLANN
// randomised KD-trees) holds every descriptor of every photo of that group;
// each descriptor row remembers its photo, and each photo its individual.
// The trees are built from a fixed seed: the same gallery gives the same
// answers on every run.
//
//   Gallery g(GalleryConfig{});
//   g.Add({"zebra-7", "photos/zebra-7_left_1.jpg", FlankGroup::kLeft, features});
//   ...
//   g.Build();                       // before any Search
//   g.Search(FlankGroup::kLeft, query.descriptors, 5, &hits);
#ifndef DOAC_IDENTIFY_GALLERY_H_
#define DOAC_IDENTIFY_GALLERY_H_

#include <array>
#include <memory>
#include <opencv2/flann.hpp>
#include <string>
#include <vector>

#include "identify/flank_group.h"
#include "identify/root_sift.h"

namespace doac {

struct GalleryConfig {
  int kd_trees = 4;  // randomised KD-trees per index
  int checks = 64;   // leaves visited per search (more: slower, closer to exact)
};

struct GalleryPhoto {
  std::string individual;
  std::string name;  // what matches.csv and messages call it (a capture key or a file)
  FlankGroup flank = FlankGroup::kAny;
  Features features;
};

// One neighbour of one query descriptor.
struct Neighbour {
  int photo = -1;     // index into Gallery::photos()
  int keypoint = -1;  // the photo's keypoint
  float dist = 0;     // Euclidean distance of the two RootSIFT descriptors
};

class Gallery {
 public:
  explicit Gallery(GalleryConfig cfg);
  Gallery(const Gallery&) = delete;
  Gallery& operator=(const Gallery&) = delete;

  // Adds a photo (before Build). Photos without keypoints are kept, so that
  // the caller can still count them, but never match.
  void Add(GalleryPhoto photo);
  // Builds the indexes; Add after Build throws.
  void Build();

  // For each row of `descriptors`, its `k` nearest gallery descriptors of
  // group `g`, nearest first (fewer when the group holds fewer): (*hits)[row].
  // A group with no descriptors gives empty lists.
  void Search(FlankGroup g, const cv::Mat& descriptors, int k,
              std::vector<std::vector<Neighbour>>* hits) const;

  const std::vector<GalleryPhoto>& photos() const { return photos_; }
  // Distinct individuals over all groups.
  int individuals() const;
  // Descriptors in group `g`.
  int descriptors(FlankGroup g) const;

 private:
  struct Index {
    cv::Mat data;                // every descriptor of the group, one row each
    std::vector<int> photo, kp;  // per row
    std::unique_ptr<cv::flann::Index> flann;
  };
  GalleryConfig cfg_;
  std::vector<GalleryPhoto> photos_;
  std::array<Index, kNumFlankGroups> index_;
  bool built_ = false;
};

}  // namespace doac

#endif  // DOAC_IDENTIFY_GALLERY_H_
