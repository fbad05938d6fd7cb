#include "sim/coat.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>

namespace doac::sim {
namespace {

uint64_t SplitMix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A generator of its own for each part of a coat (one flank, the colours),
// so a part never shifts when another draws more.
std::mt19937_64 PartRng(uint64_t key, uint64_t part) {
  return std::mt19937_64(SplitMix(key ^ SplitMix(part + 0xC0A7)));
}

double U(std::mt19937_64& r, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(r);
}

// A smooth random field: a sum of plane waves of random direction, phase
// and wavelength in [lo, hi] metres, of total amplitude `amp`.
struct Waves {
  struct W {
    double kx, ky, ph, a;
  };
  std::vector<W> w;
  Waves(std::mt19937_64& r, int n, double lo, double hi, double amp) {
    for (int i = 0; i < n; ++i) {
      const double k = 2 * M_PI / U(r, lo, hi), dir = U(r, -M_PI, M_PI);
      w.push_back({k * std::cos(dir), k * std::sin(dir), U(r, -M_PI, M_PI), amp / n});
    }
  }
  double operator()(double s, double a) const {
    double v = 0;
    for (const W& x : w) v += x.a * std::sin(x.kx * s + x.ky * a + x.ph);
    return v;
  }
};

// One zebra flank: a stripe field sin(phase) - width, over (s, a) metres
// along the body and around it from the flank's middle.
struct StripeFlank {
  double inv_lambda = 5;
  Waves warp, width;
  struct Defect {
    double s, a, q;
  };
  std::vector<Defect> defects;
  double tilt = 0;
  StripeFlank(std::mt19937_64& r, double len, double girth)
      : warp(r, 8, 0.25, 1.2, 3.5), width(r, 5, 0.12, 0.5, 0.6) {
    inv_lambda = 1.0 / U(r, 0.08, 0.12);
    tilt = U(r, -0.35, 0.35);
    const int n = static_cast<int>(U(r, 10, 18));
    for (int i = 0; i < n; ++i) {
      defects.push_back(
          {U(r, -0.4, 0.4) * len, U(r, -0.13, 0.13) * girth, U(r, 0, 1) < 0.5 ? -1.0 : 1.0});
    }
  }
  double operator()(double s, double a) const {
    // The stripes run around the body; toward the rump they lean.
    double ph = 2 * M_PI * inv_lambda * (s + tilt * a * std::max(0.0, -s)) + warp(s, a);
    for (const Defect& d : defects) ph += d.q * std::atan2(a - d.a, s - d.s);
    return std::sin(ph) - width(s, a);
  }
};

double SmoothStep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

cv::Mat Stripes(uint64_t key, double len, double girth) {
  std::mt19937_64 rr = PartRng(key, 1), rl = PartRng(key, 2);
  const StripeFlank right(rr, len, girth), left(rl, len, girth);
  // The field is smooth away from the defects' cores: sampled coarsely,
  // upsampled, then thresholded at full size.
  const int lc = kCoatCols / 4, lr = kCoatRows / 4;
  cv::Mat f(lr, lc, CV_32F);
  for (int r = 0; r < lr; ++r) {
    const double th = 2 * M_PI * (r + 0.5) / lr;
    const double c = std::cos(th);
    const double w = SmoothStep(-0.12, 0.12, c);  // 1 on the right flank
    // Around the body from each flank's middle (metres), continuous on its half.
    const double a_r = std::remainder(th, 2 * M_PI) / (2 * M_PI) * girth;
    const double a_l = std::remainder(th - M_PI, 2 * M_PI) / (2 * M_PI) * girth;
    for (int k = 0; k < lc; ++k) {
      const double s = ((k + 0.5) / lc - 0.5) * len;
      double v = 0;
      if (w > 0) v += w * right(s, a_r);
      if (w < 1) v += (1 - w) * left(s, a_l);
      f.at<float>(r, k) = static_cast<float>(v);
    }
  }
  cv::Mat big;
  cv::resize(f, big, cv::Size(kCoatCols, kCoatRows), 0, 0, cv::INTER_CUBIC);
  cv::Mat tex(kCoatRows, kCoatCols, CV_8UC3);
  const cv::Vec3f white(230, 234, 236), black(22, 20, 24);
  for (int r = 0; r < kCoatRows; ++r) {
    const float* p = big.ptr<float>(r);
    cv::Vec3b* o = tex.ptr<cv::Vec3b>(r);
    for (int k = 0; k < kCoatCols; ++k) {
      const float t = static_cast<float>(SmoothStep(-0.12, 0.12, p[k]));
      const cv::Vec3f c = t * black + (1 - t) * white;
      o[k] = cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                       cv::saturate_cast<uchar>(c[2]));
    }
  }
  return tex;
}

// A warped Voronoi diagram over the unwrapped trunk (periodic around it):
// each cell's colour from `cell_colour`, its border (within `border_m` of
// the next cell) cream when border_m > 0.
template <typename CellColour>
cv::Mat Cells(uint64_t key, double len, double girth, double cell_m, double border_m,
              const cv::Vec3b& border, CellColour cell_colour) {
  std::mt19937_64 r = PartRng(key, 3);
  const int na = std::max(3, static_cast<int>(std::lround(girth / cell_m)));
  const int ns = static_cast<int>(std::ceil(len / cell_m)) + 2;
  const double ga = girth / na, gs = cell_m;
  struct Pt {
    double s, a;
    cv::Vec3b colour;
  };
  std::vector<Pt> pts(static_cast<size_t>(na * ns));
  for (int i = 0; i < ns; ++i) {
    for (int j = 0; j < na; ++j) {
      Pt& p = pts[i * na + j];
      p.s = (i - 1 + U(r, 0.1, 0.9)) * gs - 0.5 * len;
      p.a = (j + U(r, 0.1, 0.9)) * ga;
      p.colour = cell_colour(r);
    }
  }
  const Waves ws(r, 3, 0.3, 0.9, 0.18 * cell_m), wa(r, 3, 0.3, 0.9, 0.18 * cell_m);
  const Waves wb(r, 3, 0.15, 0.5, 0.45);
  // At half size, enlarged: the borders are soft anyway.
  const int rows = kCoatRows / 2, cols = kCoatCols / 2;
  cv::Mat tex(rows, cols, CV_8UC3);
  for (int row = 0; row < rows; ++row) {
    const double a0 = (row + 0.5) / rows * girth;
    cv::Vec3b* o = tex.ptr<cv::Vec3b>(row);
    for (int k = 0; k < cols; ++k) {
      const double s0 = ((k + 0.5) / cols - 0.5) * len;
      const double s = s0 + ws(s0, a0), a = a0 + wa(s0, a0);
      const int ci = static_cast<int>(std::floor((s + 0.5 * len) / gs)) + 1;
      const int cj = static_cast<int>(std::floor(a / ga));
      double d1 = 1e9, d2 = 1e9;
      const Pt* best = nullptr;
      for (int di = -1; di <= 1; ++di) {
        const int i = std::clamp(ci + di, 0, ns - 1);
        for (int dj = -1; dj <= 1; ++dj) {
          const int jj = cj + dj, j = ((jj % na) + na) % na;
          const Pt& p = pts[i * na + j];
          // The point's copy nearest across the seam of the unwrap.
          const double da = a - (p.a + (jj - j) / na * girth);
          const double d = (s - p.s) * (s - p.s) + da * da;  // squared
          if (d < d1) {
            d2 = d1, d1 = d, best = &p;
          } else if (d < d2) {
            d2 = d;
          }
        }
      }
      const double bw = border_m * (1 + wb(s0, a0));
      const double gap = std::sqrt(d2) - std::sqrt(d1);
      const double t = border_m > 0 ? SmoothStep(0.7 * bw, 1.3 * bw, gap) : 1.0;
      const cv::Vec3b& c = best->colour;
      o[k] = cv::Vec3b(static_cast<uchar>(t * c[0] + (1 - t) * border[0]),
                       static_cast<uchar>(t * c[1] + (1 - t) * border[1]),
                       static_cast<uchar>(t * c[2] + (1 - t) * border[2]));
    }
  }
  cv::Mat big;
  cv::resize(tex, big, cv::Size(kCoatCols, kCoatRows), 0, 0, cv::INTER_LINEAR);
  return big;
}

cv::Vec3b Jitter(std::mt19937_64& r, cv::Vec3b c, double spread) {
  const double k = U(r, 1 - spread, 1 + spread);
  return cv::Vec3b(cv::saturate_cast<uchar>(c[0] * k), cv::saturate_cast<uchar>(c[1] * k),
                   cv::saturate_cast<uchar>(c[2] * k));
}

cv::Mat Plain(const std::string& species, uint64_t key) {
  std::mt19937_64 r = PartRng(key, 4);
  cv::Vec3b base(120, 140, 160), belly(200, 210, 220);  // onager: grey-brown, pale belly
  if (species == "gazelle") base = cv::Vec3b(70, 130, 190), belly = cv::Vec3b(225, 230, 235);
  base = Jitter(r, base, 0.08);
  cv::Mat tex(64, 64, CV_8UC3);
  for (int row = 0; row < tex.rows; ++row) {
    const double th = 2 * M_PI * (row + 0.5) / tex.rows;
    const double t = SmoothStep(0.85, 0.95, -std::sin(th));  // 1 under the belly
    const cv::Vec3b c(static_cast<uchar>((1 - t) * base[0] + t * belly[0]),
                      static_cast<uchar>((1 - t) * base[1] + t * belly[1]),
                      static_cast<uchar>((1 - t) * base[2] + t * belly[2]));
    tex.row(row).setTo(cv::Scalar(c[0], c[1], c[2]));
  }
  return tex;
}

}  // namespace

CoatKind CoatKindOf(const std::string& species) {
  if (species == "zebra") return CoatKind::kStripes;
  if (species == "giraffe") return CoatKind::kPatches;
  if (species == "wild_dog") return CoatKind::kBlotches;
  return CoatKind::kPlain;
}

const char* CoatKindName(CoatKind k) {
  switch (k) {
    case CoatKind::kPlain:
      return "plain";
    case CoatKind::kStripes:
      return "stripes";
    case CoatKind::kPatches:
      return "patches";
    case CoatKind::kBlotches:
      return "blotches";
  }
  return "?";
}

uint64_t CoatKey(uint64_t population_seed, int index) {
  return SplitMix(SplitMix(population_seed ^ 0x9091A710ull) + static_cast<uint64_t>(index));
}

Coat MakeCoat(const std::string& species, uint64_t key, double length_m, double girth_m) {
  Coat c;
  c.kind = CoatKindOf(species);
  c.key = key;
  cv::Mat tex;
  switch (c.kind) {
    case CoatKind::kStripes:
      tex = Stripes(key, length_m, girth_m);
      break;
    case CoatKind::kPatches: {
      std::mt19937_64 r = PartRng(key, 5);
      tex = Cells(key, length_m, girth_m, U(r, 0.26, 0.36), 0.03, cv::Vec3b(175, 215, 232),
                  [](std::mt19937_64& r) { return Jitter(r, cv::Vec3b(40, 85, 150), 0.2); });
      break;
    }
    case CoatKind::kBlotches:
      tex = Cells(key, length_m, girth_m, 0.12, 0, cv::Vec3b(), [](std::mt19937_64& r) {
        static const cv::Vec3b palette[] = {{25, 25, 28}, {60, 120, 170}, {200, 220, 230}};
        return palette[static_cast<int>(U(r, 0, 2.999))];
      });
      break;
    case CoatKind::kPlain:
      tex = Plain(species, key);
      break;
  }
  c.pyramid.push_back(tex);
  while (c.pyramid.back().cols > 16 && c.pyramid.back().rows > 16) {
    cv::Mat half;
    cv::pyrDown(c.pyramid.back(), half);
    c.pyramid.push_back(half);
  }
  return c;
}

std::shared_ptr<const Coat> CachedCoat(const std::string& species, uint64_t key, double length_m,
                                       double girth_m) {
  using Key = std::tuple<std::string, uint64_t, long, long>;
  static std::mutex mu;
  static std::map<Key, std::shared_ptr<const Coat>> cache;
  const Key k{species, key, std::lround(length_m * 1000), std::lround(girth_m * 1000)};
  {
    std::lock_guard<std::mutex> lock(mu);
    const auto it = cache.find(k);
    if (it != cache.end()) return it->second;
  }
  auto coat = std::make_shared<const Coat>(MakeCoat(species, key, length_m, girth_m));
  std::lock_guard<std::mutex> lock(mu);
  if (cache.size() >= 256) cache.clear();  // a new population: start afresh
  return cache.emplace(k, coat).first->second;
}

cv::Mat FlankOf(const Coat& c, bool right) {
  const cv::Mat& t = c.texture();
  const int sixth = t.rows / 6;
  if (!right) return t.rowRange(t.rows / 2 - sixth, t.rows / 2 + sixth).clone();
  cv::Mat out;
  cv::vconcat(t.rowRange(t.rows - sixth, t.rows), t.rowRange(0, sixth), out);
  return out;
}

}  // namespace doac::sim
