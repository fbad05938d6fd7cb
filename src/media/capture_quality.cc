#include "media/capture_quality.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doac {

QualityConfig QualityConfigFromConfig(const Json& config) {
  const Json& s = GetSection(config, "capture_quality", "");
  const std::string w = "capture_quality";
  QualityConfig c;
  c.full_size_px = GetNumber(s, "full_size_px", c.full_size_px, w);
  c.sharpness_half = GetNumber(s, "sharpness_half", c.sharpness_half, w);
  c.edge_penalty = GetNumber(s, "edge_penalty", c.edge_penalty, w);
  c.edge_margin_px = GetNumber(s, "edge_margin_px", c.edge_margin_px, w);
  if (!(c.full_size_px > 0)) throw Error(w + ".full_size_px: must be positive");
  if (!(c.sharpness_half > 0)) throw Error(w + ".sharpness_half: must be positive");
  if (!(c.edge_penalty >= 0 && c.edge_penalty <= 1)) {
    throw Error(w + ".edge_penalty: must be in [0, 1]");
  }
  if (!(c.edge_margin_px >= 0)) throw Error(w + ".edge_margin_px: must not be negative");
  return c;
}

double LaplacianVariance(const cv::Mat& img) {
  if (img.empty()) return 0;
  cv::Mat grey;
  if (img.channels() == 3) {
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  } else if (img.channels() == 4) {
    cv::cvtColor(img, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = img;
  }
  const double k = 256.0 / std::max(1, std::min(grey.cols, grey.rows));
  cv::Mat scaled;
  cv::resize(grey, scaled, cv::Size(), k, k, k < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::Mat lap;
  cv::Laplacian(scaled, lap, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(lap, mean, stddev);
  return stddev[0] * stddev[0];
}

QualityScore ScoreCapture(const cv::Mat& frame, const Box& box, int frame_w, int frame_h,
                          float pose_prob, const std::vector<Box>& others,
                          const QualityConfig& cfg) {
  QualityScore q;
  const Box c = box.Clipped(frame_w, frame_h);
  q.size = std::min(1.0, std::max(0.0, static_cast<double>(c.min_side())) / cfg.full_size_px);
  if (!frame.empty()) {
    const int x1 = std::clamp(static_cast<int>(std::floor(c.x1)), 0, frame.cols);
    const int y1 = std::clamp(static_cast<int>(std::floor(c.y1)), 0, frame.rows);
    const int x2 = std::clamp(static_cast<int>(std::ceil(c.x2)), 0, frame.cols);
    const int y2 = std::clamp(static_cast<int>(std::ceil(c.y2)), 0, frame.rows);
    if (x2 > x1 && y2 > y1) {
      q.laplacian_var = LaplacianVariance(frame(cv::Rect(x1, y1, x2 - x1, y2 - y1)));
    }
    q.sharpness = q.laplacian_var / (q.laplacian_var + cfg.sharpness_half);
  } else {
    q.sharpness = 1;  // unknown without pixels: ranks on the other factors
  }
  q.pose = std::clamp(static_cast<double>(pose_prob), 0.0, 1.0);
  const double m = cfg.edge_margin_px;
  const bool touches = box.x1 <= m || box.y1 <= m || box.x2 >= frame_w - m || box.y2 >= frame_h - m;
  q.edge = touches ? cfg.edge_penalty : 1.0;
  double covered = 0;
  const double area = c.area();
  for (const Box& o : others) {
    if (area <= 0) break;
    covered = std::max(covered, static_cast<double>(IntersectionArea(c, o)) / area);
  }
  q.overlap = 1.0 - std::min(1.0, covered);
  q.score = q.size * q.sharpness * q.pose * q.edge * q.overlap;
  return q;
}

Json QualityJson(const QualityScore& q) {
  return Json{{"score", q.score},
              {"size", q.size},
              {"sharpness", q.sharpness},
              {"pose", q.pose},
              {"edge", q.edge},
              {"overlap", q.overlap},
              {"laplacian_var", q.laplacian_var}};
}

QualityScore QualityFromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) throw Error(where + ": expected an object with a score");
  QualityScore q;
  auto num = [&](const char* k, double* v, bool required) {
    if (!j.contains(k)) {
      if (required) throw Error(where + "." + k + ": missing");
      return;
    }
    if (!j[k].is_number()) throw Error(where + "." + k + ": expected a number");
    *v = j[k].get<double>();
  };
  num("score", &q.score, true);
  num("size", &q.size, false);
  num("sharpness", &q.sharpness, false);
  num("pose", &q.pose, false);
  num("edge", &q.edge, false);
  num("overlap", &q.overlap, false);
  num("laplacian_var", &q.laplacian_var, false);
  return q;
}

}  // namespace doac
