// Individual coats: every simulated animal wears a coat of its own, drawn
// from the population seed (sim.population_seed) and its index in the herd,
// never from the episode seed, so two missions over one population meet the
// same individuals:
//
//   zebra     stripes from a phase field, bent by smooth noise, forked where
//             the field has a defect, of varying width; each flank from its
//             own draws (the two sides of a zebra differ)
//   giraffe   reticulated patches (a warped Voronoi diagram: brown cells,
//             cream borders), each flank from its own points
//   wild_dog  tri-coloured blotches (black, tan, cream)
//   others    plain (onager, gazelle, any configured species): an individual
//             shade only, nothing to identify them by
//
// A coat is a texture over the body's trunk, an ellipsoid (sim/render.cc):
// column c is the position along the body, tail (u = -0.5) to nose
// (u = +0.5), row r the angle around it, theta = 2 pi r / rows, where theta 0
// is the middle of the right flank, pi/2 the spine, pi the left flank and
// 3 pi/2 the belly. Textures are made once per individual and cached.
#ifndef DOAC_SIM_COAT_H_
#define DOAC_SIM_COAT_H_

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace doac::sim {

enum class CoatKind { kPlain, kStripes, kPatches, kBlotches };
CoatKind CoatKindOf(const std::string& species);
const char* CoatKindName(CoatKind k);

// The coat key of animal `index` of a population: a hash of both.
uint64_t CoatKey(uint64_t population_seed, int index);

struct Coat {
  CoatKind kind = CoatKind::kPlain;
  uint64_t key = 0;
  // BGR texture (rows: around the body, cols: along it) and its halvings,
  // pyramid[0] full size, for drawing at a distance without aliasing.
  std::vector<cv::Mat> pyramid;
  const cv::Mat& texture() const { return pyramid.front(); }
};

// Texture size: columns along the body, rows around it.
inline constexpr int kCoatCols = 1024, kCoatRows = 1024;

// The coat of one individual: the same species and key give the same coat.
// `length_m` and `girth_m` (the trunk's length and circumference) set the
// pattern's scale in metres.
Coat MakeCoat(const std::string& species, uint64_t key, double length_m, double girth_m);

// MakeCoat, made once per (species, key, sizes) and kept (thread-safe; at
// most a few hundred coats are kept).
std::shared_ptr<const Coat> CachedCoat(const std::string& species, uint64_t key, double length_m,
                                       double girth_m);

// The rows of the texture that show flank `right` (theta within 60 degrees
// of the flank's middle), for tests and studies.
cv::Mat FlankOf(const Coat& c, bool right);

}  // namespace doac::sim

#endif  // DOAC_SIM_COAT_H_
