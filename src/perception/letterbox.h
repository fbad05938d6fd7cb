// Letterboxing as ultralytics does it: scale to fit a square input keeping the
// aspect ratio, pad the rest with grey 114 centred, and map boxes back.
// Torch-free so it can be tested and benchmarked without a model.
#ifndef DOAC_PERCEPTION_LETTERBOX_H_
#define DOAC_PERCEPTION_LETTERBOX_H_

#include "core/types.h"

namespace cv {
class Mat;
}

namespace doac {

// How one source image sits inside the square model input.
struct Letterbox {
  int src_w = 0, src_h = 0;  // original image
  int size = 640;            // model input side
  float gain = 1;            // input px per source px
  int new_w = 0, new_h = 0;  // resized image inside the input
  int left = 0, top = 0;     // padding before the resized image

  // Box in input pixels -> source pixels, clipped to the source image.
  Box ToSource(const Box& input_box) const;
};

// ultralytics LetterBox(auto=False, center=True): gain = min(size/h, size/w),
// new = round(src * gain), left = round(dw - 0.1), top = round(dh - 0.1) with
// dw, dh the half paddings.
Letterbox ComputeLetterbox(int src_w, int src_h, int size);

// How LetterboxToChw lays out the 3 * size * size floats.
enum class PixelLayout {
  kPlanar,       // planes R, G, B (NCHW, contiguous)
  kInterleaved,  // R, G, B per pixel (NCHW with channels-last strides)
};

// Fills `out` (3 * size * size floats) with the letterboxed image in RGB
// order scaled to 0..1; padding is 114/255. `bgr` is an 8-bit 3-channel
// OpenCV image. Resizing is bilinear (cv::INTER_LINEAR, as ultralytics).
void LetterboxToChw(const cv::Mat& bgr, const Letterbox& lb, float* out,
                    PixelLayout layout = PixelLayout::kPlanar);

}  // namespace doac

#endif  // DOAC_PERCEPTION_LETTERBOX_H_
