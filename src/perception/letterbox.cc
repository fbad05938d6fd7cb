#include "perception/letterbox.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doac {

Letterbox ComputeLetterbox(int src_w, int src_h, int size) {
  if (src_w <= 0 || src_h <= 0 || size <= 0) throw Error("letterbox: empty image or input size");
  Letterbox lb;
  lb.src_w = src_w;
  lb.src_h = src_h;
  lb.size = size;
  lb.gain = std::min(static_cast<float>(size) / src_h, static_cast<float>(size) / src_w);
  lb.new_w = std::min(size, static_cast<int>(std::lround(src_w * lb.gain)));
  lb.new_h = std::min(size, static_cast<int>(std::lround(src_h * lb.gain)));
  const float dw = (size - lb.new_w) / 2.f;
  const float dh = (size - lb.new_h) / 2.f;
  lb.left = static_cast<int>(std::lround(dw - 0.1f));
  lb.top = static_cast<int>(std::lround(dh - 0.1f));
  return lb;
}

Box Letterbox::ToSource(const Box& b) const {
  Box s{(b.x1 - left) / gain, (b.y1 - top) / gain, (b.x2 - left) / gain, (b.y2 - top) / gain};
  return s.Clipped(src_w, src_h);
}

void LetterboxToChw(const cv::Mat& bgr, const Letterbox& lb, float* out, PixelLayout layout) {
  if (bgr.type() != CV_8UC3) throw Error("letterbox: expected an 8-bit BGR image");
  cv::Mat resized;
  if (lb.new_w == bgr.cols && lb.new_h == bgr.rows) {
    resized = bgr;
  } else {
    cv::resize(bgr, resized, cv::Size(lb.new_w, lb.new_h), 0, 0, cv::INTER_LINEAR);
  }
  const int s = lb.size;
  const size_t plane = static_cast<size_t>(s) * s;
  const float pad = 114.f / 255.f;
  std::fill(out, out + 3 * plane, pad);
  constexpr float k = 1.f / 255.f;
  if (layout == PixelLayout::kInterleaved) {
    for (int y = 0; y < lb.new_h; ++y) {
      const uint8_t* row = resized.ptr<uint8_t>(y);
      float* o = out + 3 * (static_cast<size_t>(y + lb.top) * s + lb.left);
      for (int x = 0; x < lb.new_w; ++x) {
        o[3 * x] = row[3 * x + 2] * k;
        o[3 * x + 1] = row[3 * x + 1] * k;
        o[3 * x + 2] = row[3 * x] * k;
      }
    }
    return;
  }
  float* r = out;
  float* g = out + plane;
  float* b = out + 2 * plane;
  for (int y = 0; y < lb.new_h; ++y) {
    const uint8_t* row = resized.ptr<uint8_t>(y);
    const size_t o = static_cast<size_t>(y + lb.top) * s + lb.left;
    for (int x = 0; x < lb.new_w; ++x) {
      b[o + x] = row[3 * x] * k;
      g[o + x] = row[3 * x + 1] * k;
      r[o + x] = row[3 * x + 2] * k;
    }
  }
}

}  // namespace doac
