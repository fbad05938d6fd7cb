#include "ui/overlay.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

namespace doac::ui {
namespace {

const cv::Scalar kGrey(200, 200, 200), kGreen(60, 220, 60), kRed(40, 40, 230), kYellow(0, 220, 255),
    kDark(30, 30, 30);

void Label(cv::Mat& img, const std::string& text, cv::Point at, double scale, cv::Scalar color) {
  int base = 0;
  const cv::Size s = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::rectangle(img, cv::Rect(at.x, at.y - s.height - 3, s.width + 4, s.height + base + 4), kDark,
                cv::FILLED);
  cv::putText(img, text, cv::Point(at.x + 2, at.y), cv::FONT_HERSHEY_SIMPLEX, scale, color, 1,
              cv::LINE_AA);
}

}  // namespace

cv::Mat DrawOverlay(const LiveFrame& f, const cv::Mat& picture, int max_width) {
  const int fw = f.width > 0 ? f.width : (picture.empty() ? 1280 : picture.cols);
  const int fh = f.height > 0 ? f.height : (picture.empty() ? 720 : picture.rows);
  const double scale = std::min(1.0, static_cast<double>(std::max(64, max_width)) / fw);
  const cv::Size size(std::max(1, static_cast<int>(fw * scale)),
                      std::max(1, static_cast<int>(fh * scale)));
  cv::Mat img;
  if (picture.empty()) {
    img = cv::Mat(size, CV_8UC3, cv::Scalar(45, 45, 45));
  } else {
    cv::resize(picture, img, size, 0, 0, cv::INTER_AREA);
    if (img.type() != CV_8UC3) img = cv::Mat(size, CV_8UC3, cv::Scalar(45, 45, 45));
  }
  // Detections' pixels are in the frame's coordinates.
  const double sx = static_cast<double>(size.width) / fw,
               sy = static_cast<double>(size.height) / fh;
  auto rect = [&](const Box& b) {
    return cv::Rect(cv::Point(static_cast<int>(b.x1 * sx), static_cast<int>(b.y1 * sy)),
                    cv::Point(static_cast<int>(b.x2 * sx), static_cast<int>(b.y2 * sy)));
  };
  const double text = std::clamp(size.width / 1600.0, 0.35, 0.8);
  for (const Detection& d : f.detections) {
    const cv::Rect r = rect(d.box);
    cv::rectangle(img, r, kGrey, 1, cv::LINE_AA);
    if (d.track_id >= 0) Label(img, "id" + std::to_string(d.track_id), r.tl(), text, kGrey);
  }
  const ControlOutput& o = f.out;
  if (o.has_target) {
    const cv::Rect r = rect(o.target_box);
    cv::rectangle(img, r, kGreen, 2, cv::LINE_AA);
    std::string label = "target";
    if (o.target_track >= 0) label += " id" + std::to_string(o.target_track);
    if (o.pose_smooth) label += std::string(" ") + PoseName(*o.pose_smooth);
    Label(img, label, cv::Point(r.x, r.y + r.height + static_cast<int>(22 * text)), text, kGreen);
    if (o.pose_probs) {
      // One bar per pose, in canonical order, under the label.
      const int bw = std::max(4, static_cast<int>(12 * text / 0.5)), bh = bw * 3;
      const int x0 = r.x, y0 = r.y + r.height + static_cast<int>(30 * text) + bh;
      for (Pose p : AllPoses()) {
        const int i = static_cast<int>(p);
        const double v = std::clamp((*o.pose_probs)[i], 0.f, 1.f);
        const cv::Point bl(x0 + i * (bw + 2), y0);
        cv::rectangle(img, cv::Rect(bl.x, bl.y - bh, bw, bh), kDark, cv::FILLED);
        cv::rectangle(img,
                      cv::Rect(bl.x, bl.y - static_cast<int>(bh * v), bw, static_cast<int>(bh * v)),
                      IsLateral(p) ? kGreen : kYellow, cv::FILLED);
      }
    }
  }
  std::string state = StateName(o.state);
  if (f.hold) state += "  operator hold";
  if (!f.failsafe.empty()) state += "  failsafe: " + f.failsafe;
  char info[96];
  std::snprintf(info, sizeof info, "frame %lld  t %.1f s", static_cast<long long>(f.frame_idx),
                f.t);
  const bool alarm = f.hold || !f.failsafe.empty() || o.state == MissionState::kHold;
  Label(img, state, cv::Point(6, static_cast<int>(28 * text / 0.5)), text * 1.2,
        alarm ? kRed : kGreen);
  Label(img, info, cv::Point(6, size.height - 8), text, kGrey);
  return img;
}

}  // namespace doac::ui
