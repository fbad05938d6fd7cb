#include "sim/render.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "sim/coat.h"

namespace doac::sim {
namespace {

cv::Point ToPt(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
}

// Projects a polygon of NED points; false (nothing is drawn) if any point is
// at or behind the camera (Camera::Project's near plane) or projects absurdly
// far outside the frame.
bool ProjectAll(const Camera& cam, const DroneState& d, const std::vector<Eigen::Vector3d>& pts,
                std::vector<cv::Point>* out) {
  out->clear();
  for (const auto& p : pts) {
    Eigen::Vector2d px;
    if (!cam.Project(d, p, &px)) return false;
    if (std::abs(px.x()) > 1e6 || std::abs(px.y()) > 1e6) return false;
    out->push_back(ToPt(px));
  }
  return true;
}

// The largest line thickness or radius drawn: a quarter of the frame's
// smaller side, far below OpenCV's limit of 32767.
int MaxThickness(const cv::Mat& img) { return std::max(2, std::min(img.cols, img.rows) / 4); }

void FillHull(cv::Mat& img, const std::vector<cv::Point>& pts, const cv::Scalar& colour) {
  if (pts.size() < 3) return;
  std::vector<cv::Point> hull;
  cv::convexHull(pts, hull);
  cv::fillConvexPoly(img, hull, colour, cv::LINE_AA);
}

// The trunk is an ellipsoid: semi-axes 0.4 L along the heading, W / 2
// across, 0.27 H up, centred 0.7 H above the ground (the legs below).
struct Trunk {
  Eigen::Vector3d c, fw, sd, up;
  double a, ry, rz;
  explicit Trunk(const Animal& an) {
    fw = Eigen::Vector3d(std::cos(an.heading), std::sin(an.heading), 0);
    sd = Eigen::Vector3d(-std::sin(an.heading), std::cos(an.heading), 0);  // to its right
    up = Eigen::Vector3d(0, 0, -1);
    const double L = an.species.length_m, W = an.species.width_m, H = an.species.height_m;
    c = Eigen::Vector3d(an.pos.x(), an.pos.y(), -0.7 * H);
    a = 0.4 * L, ry = 0.5 * W, rz = 0.27 * H;
  }
  double length() const { return 2 * a; }
  double girth() const {  // Ramanujan's ellipse perimeter
    return M_PI * (3 * (ry + rz) - std::sqrt((3 * ry + rz) * (ry + 3 * rz)));
  }
};

// Points on an ellipsoid section (a ring across the body at fraction u of
// the length) for the body outline.
std::vector<Eigen::Vector3d> Ring(const Trunk& t, double u, double scale, int n) {
  const double k = std::sqrt(std::max(0.0, 1 - (2 * u) * (2 * u)));
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const double th = 2 * M_PI * i / n;
    out.push_back(t.c + 2 * u * t.a * t.fw +
                  k * scale * (t.ry * std::cos(th) * t.sd + t.rz * std::sin(th) * t.up));
  }
  return out;
}

// The sun, high in the north-east (NED, toward the sun): the trunk is lit
// by it and the sky, so a flank's brightness depends on the animal's heading.
const Eigen::Vector3d kSun = Eigen::Vector3d(0.45, 0.35, -0.82).normalized();
constexpr double kAmbient = 0.6, kDiffuse = 0.5;
// The shutter: 1/1000 s, the exposure of a wildlife camera in daylight.
constexpr double kExposureS = 1e-3;

cv::Vec3b Sample(const cv::Mat& tex, double col, double row) {
  const int w = tex.cols, h = tex.rows;
  col = std::clamp(col - 0.5, 0.0, w - 1.0);
  row -= 0.5;
  const int c0 = static_cast<int>(col), c1 = std::min(c0 + 1, w - 1);
  const double fr = std::floor(row);
  const int r0 = ((static_cast<int>(fr) % h) + h) % h, r1 = (r0 + 1) % h;
  const double fc = col - c0, rr = row - fr;
  const cv::Vec3b &a = tex.at<cv::Vec3b>(r0, c0), &b = tex.at<cv::Vec3b>(r0, c1),
                  &c = tex.at<cv::Vec3b>(r1, c0), &d = tex.at<cv::Vec3b>(r1, c1);
  cv::Vec3b o;
  for (int i = 0; i < 3; ++i) {
    o[i] = static_cast<uchar>((1 - rr) * ((1 - fc) * a[i] + fc * b[i]) +
                              rr * ((1 - fc) * c[i] + fc * d[i]) + 0.5);
  }
  return o;
}

// Draws the coat on the trunk: every pixel of `rect` whose ray meets the
// ellipsoid gets the texture at that point of the body, lit. The pyramid
// level matches the texture's size on screen, so distant coats do not alias.
void DrawCoat(cv::Mat& img, const Camera& cam, const DroneState& d, const Trunk& t,
              const Coat& coat, const cv::Rect& rect) {
  Eigen::Vector3d c, fwd, right, down;
  cam.Pose3(d, &c, &fwd, &right, &down);
  // Into the ellipsoid's frame, scaled to a unit sphere.
  auto local = [&](const Eigen::Vector3d& v) {
    return Eigen::Vector3d(v.dot(t.fw) / t.a, v.dot(t.sd) / t.ry, v.dot(t.up) / t.rz);
  };
  const Eigen::Vector3d o = local(c - t.c);
  const double cc = o.squaredNorm() - 1;
  if (cc <= 0) return;  // the lens is inside the body
  const double f = cam.focal_px(), cx = 0.5 * cam.config().width, cy = 0.5 * cam.config().height;
  // Ray of pixel (x, y) = D0 + x Dx + y Dy (not normalised; t is a scale).
  const Eigen::Vector3d Dx = local(right), Dy = local(down);
  const Eigen::Vector3d D0 = local(f * fwd) - cx * Dx - cy * Dy;
  // Texels per pixel at the trunk's distance.
  const double z = std::max(0.1, (t.c - c).dot(fwd));
  const double m_per_px = z / f;
  const cv::Mat& tex0 = coat.texture();
  const double ratio = m_per_px * std::max(tex0.cols / t.length(), tex0.rows / t.girth());
  const int level = std::clamp(static_cast<int>(std::floor(std::log2(std::max(ratio, 1e-9)))), 0,
                               static_cast<int>(coat.pyramid.size()) - 1);
  const cv::Mat& tex = coat.pyramid[level];
  const double kc = tex.cols, kr = tex.rows / (2 * M_PI);
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    const Eigen::Vector3d Dy0 = D0 + (y + 0.5) * Dy;
    for (int x = rect.x; x < rect.x + rect.width; ++x) {
      const Eigen::Vector3d dir = Dy0 + (x + 0.5) * Dx;
      const double A = dir.squaredNorm(), B = o.dot(dir);
      const double disc = B * B - A * cc;
      if (disc < 0) continue;
      const double s = (-B - std::sqrt(disc)) / A;
      if (s <= 0) continue;
      const Eigen::Vector3d q = o + s * dir;  // on the unit sphere
      const double u = 0.5 * q.x(), th = std::atan2(q.z(), q.y());
      const Eigen::Vector3d n =
          (q.x() / t.a * t.fw + q.y() / t.ry * t.sd + q.z() / t.rz * t.up).normalized();
      const double light = kAmbient + kDiffuse * std::max(0.0, n.dot(kSun));
      const cv::Vec3b v = Sample(tex, (u + 0.5) * kc, th * kr);
      row[x] =
          cv::Vec3b(cv::saturate_cast<uchar>(v[0] * light), cv::saturate_cast<uchar>(v[1] * light),
                    cv::saturate_cast<uchar>(v[2] * light));
    }
  }
}

// The frame's blur over an animal's pixels: the lens (a little), and the
// shutter's motion blur of the animal moving across the image.
void BlurAnimal(cv::Mat& img, const Camera& cam, const DroneState& d, const Animal& a,
                cv::Rect rect, const cv::Rect& clip) {
  rect = (rect + cv::Size(8, 8) - cv::Point(4, 4)) & clip;
  if (rect.width < 3 || rect.height < 3) return;
  cv::Mat roi = img(rect);
  cv::GaussianBlur(roi, roi, cv::Size(3, 3), 0.5);
  Eigen::Vector3d c, fwd, right, down;
  cam.Pose3(d, &c, &fwd, &right, &down);
  const Eigen::Vector3d p(a.pos.x(), a.pos.y(), -0.7 * a.species.height_m);
  const double z = (p - c).dot(fwd);
  if (z < 0.1) return;
  const Eigen::Vector3d va(a.speed * std::cos(a.heading), a.speed * std::sin(a.heading), 0);
  const Eigen::Vector3d rel = va - (d.vel + d.gust);
  const double k = cam.focal_px() / z * kExposureS;
  const double bx = rel.dot(right) * k, by = rel.dot(down) * k;
  const double len = std::hypot(bx, by);
  if (!(len >= 1.0)) return;
  const int n = std::min(31, static_cast<int>(std::ceil(len)) | 1);
  cv::Mat kernel = cv::Mat::zeros(n, n, CV_32F);
  const cv::Point2d mid(n / 2, n / 2), dir(bx / len, by / len);
  cv::line(kernel, mid - dir * (0.5 * std::min(len, 31.0)), mid + dir * (0.5 * std::min(len, 31.0)),
           cv::Scalar(1), 1, cv::LINE_AA);
  const double sum = cv::sum(kernel)[0];
  if (sum <= 0) return;
  kernel /= sum;
  cv::filter2D(roi, roi, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
}

// Draws one animal; its pixels' bounding box in *drawn (empty: nothing).
void DrawAnimal(cv::Mat& img, const Camera& cam, const DroneState& d, const Animal& a,
                const cv::Rect& clip, cv::Rect* drawn) {
  *drawn = cv::Rect();
  const Eigen::Vector3d fw(std::cos(a.heading), std::sin(a.heading), 0);
  const Eigen::Vector3d base(a.pos.x(), a.pos.y(), 0);
  const double L = a.species.length_m, H = a.species.height_m;
  const bool giraffe = a.species.name == "giraffe";
  const Trunk trunk(a);
  const std::shared_ptr<const Coat> coat =
      CachedCoat(a.species.name, a.coat, trunk.length(), trunk.girth());
  const cv::Scalar mean = cv::mean(coat->pyramid.back());
  const cv::Scalar body = mean * kAmbient * 1.2;
  const cv::Scalar mark = giraffe ? cv::Scalar(20, 60, 120) : cv::Scalar(25, 25, 25);
  const cv::Rect frame(0, 0, img.cols, img.rows);
  std::vector<cv::Point> pts, seen;
  // Legs.
  for (double u : {-0.3, 0.3}) {
    if (ProjectAll(cam, d, {base + u * L * fw, base + u * L * fw + Eigen::Vector3d(0, 0, -0.6 * H)},
                   &pts)) {
      cv::line(img, pts[0], pts[1], mark, std::max(1, static_cast<int>(img.cols / 800)),
               cv::LINE_AA);
      seen.insert(seen.end(), pts.begin(), pts.end());
    }
  }
  // Trunk: hull of rings, then the coat on it.
  std::vector<cv::Point> all;
  for (double u = -0.5; u <= 0.5001; u += 0.1) {
    if (ProjectAll(cam, d, Ring(trunk, u, 1.0, 16), &pts))
      all.insert(all.end(), pts.begin(), pts.end());
  }
  FillHull(img, all, body);
  if (all.size() >= 3) {
    const cv::Rect hull = cv::boundingRect(all) & clip;
    if (hull.area() > 0) DrawCoat(img, cam, d, trunk, *coat, hull);
    seen.insert(seen.end(), all.begin(), all.end());
  }
  // Neck and head toward the heading: the flank is unambiguous.
  const Eigen::Vector3d shoulder = base + 0.4 * L * fw + Eigen::Vector3d(0, 0, -0.8 * H);
  const Eigen::Vector3d head =
      base + 0.6 * L * fw + Eigen::Vector3d(0, 0, -(giraffe ? 1.0 : 0.95) * H);
  if (ProjectAll(cam, d, {shoulder, head}, &pts)) {
    // The head's radius in pixels: 12 % of the height seen at the head. A
    // head right in front of the lens would be enormous (OpenCV aborts on a
    // thickness above 32767), so it is bounded by the frame.
    Eigen::Vector2d c0, c1;
    double r_px = 2;
    if (cam.Project(d, head, &c0) && cam.Project(d, head + Eigen::Vector3d(0, 0, -0.12 * H), &c1)) {
      r_px = (c1 - c0).norm();
    }
    const int r = static_cast<int>(
        std::clamp(std::isfinite(r_px) ? r_px : 2.0, 2.0, static_cast<double>(MaxThickness(img))));
    cv::line(img, pts[0], pts[1], body, r, cv::LINE_AA);
    cv::circle(img, pts[1], r, body, cv::FILLED, cv::LINE_AA);
    cv::circle(img, pts[1], std::max(1, r / 3), mark, cv::FILLED, cv::LINE_AA);
    for (const cv::Point& p : pts) {
      seen.push_back(p - cv::Point(r, r));
      seen.push_back(p + cv::Point(r, r));
    }
  }
  if (!seen.empty()) *drawn = cv::boundingRect(seen) & frame;
}

}  // namespace

cv::Mat RenderView(const Camera& cam, const DroneState& d, const std::vector<Animal>& animals,
                   const std::vector<Bush>& bushes, const cv::Rect& clip_in) {
  const int W = cam.config().width, H = cam.config().height;
  // Coats and blur are finished inside `clip` and a margin wider than any
  // blur kernel, so that they are exact inside `clip`.
  const cv::Rect full(0, 0, W, H);
  const cv::Rect clip =
      clip_in.area() > 0 ? (clip_in + cv::Size(96, 96) - cv::Point(48, 48)) & full : full;
  // With a clip the pixels outside it are left as they come (never read).
  cv::Mat img(H, W, CV_8UC3);
  img(clip).setTo(cv::Scalar(70, 130, 150));  // dry grass
  // Sky above the horizon row, if the horizon is in view.
  const double horizon = 0.5 * H + cam.focal_px() * std::tan(d.gimbal_pitch_deg * M_PI / 180.0);
  if (horizon > 0) {
    const cv::Rect sky = cv::Rect(0, 0, W, static_cast<int>(std::min<double>(H, horizon))) & clip;
    if (sky.area() > 0) img(sky).setTo(cv::Scalar(230, 200, 160));
  }
  // A 5 m ground grid around the drone gives scale and perspective.
  const double gx = std::floor(d.pos.x() / 5) * 5, gy = std::floor(d.pos.y() / 5) * 5;
  std::vector<cv::Point> pts;
  for (int i = -30; i <= 30; ++i) {
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<cv::Point> line;
      for (int j = -30; j <= 30; ++j) {
        const Eigen::Vector3d p = axis == 0 ? Eigen::Vector3d(gx + 5 * i, gy + 5 * j, 0)
                                            : Eigen::Vector3d(gx + 5 * j, gy + 5 * i, 0);
        Eigen::Vector2d px;
        if (cam.Project(d, p, &px) && std::abs(px.x()) < 1e5 && std::abs(px.y()) < 1e5) {
          line.push_back(ToPt(px));
        } else if (line.size() > 1) {
          cv::polylines(img, line, false, cv::Scalar(60, 115, 135), 1, cv::LINE_AA);
          line.clear();
        } else {
          line.clear();
        }
      }
      if (line.size() > 1)
        cv::polylines(img, line, false, cv::Scalar(60, 115, 135), 1, cv::LINE_AA);
    }
  }
  // Far things first.
  struct Item {
    double dist;
    int kind;  // 0 animal, 1 bush
    int idx;
  };
  std::vector<Item> items;
  for (size_t i = 0; i < animals.size(); ++i) {
    items.push_back({(d.pos.head<2>() - animals[i].pos).norm(), 0, static_cast<int>(i)});
  }
  for (size_t i = 0; i < bushes.size(); ++i) {
    items.push_back({(d.pos.head<2>() - bushes[i].pos).norm(), 1, static_cast<int>(i)});
  }
  std::sort(items.begin(), items.end(),
            [](const Item& a, const Item& b) { return a.dist > b.dist; });
  for (const Item& it : items) {
    if (it.kind == 0) {
      cv::Rect drawn;
      DrawAnimal(img, cam, d, animals[it.idx], clip, &drawn);
      if (drawn.area() > 0) BlurAnimal(img, cam, d, animals[it.idx], drawn, clip);
      continue;
    }
    const Bush& b = bushes[it.idx];
    std::vector<Eigen::Vector3d> cyl;
    for (int k = 0; k < 16; ++k) {
      const double th = 2 * M_PI * k / 16;
      const Eigen::Vector3d p(b.pos.x() + b.radius_m * std::cos(th),
                              b.pos.y() + b.radius_m * std::sin(th), 0);
      cyl.push_back(p);
      cyl.push_back(p + Eigen::Vector3d(0, 0, -b.height_m));
    }
    if (ProjectAll(cam, d, cyl, &pts)) FillHull(img, pts, cv::Scalar(40, 90, 45));
  }
  return img;
}

cv::Mat RenderTrajectory(const TrajectoryPicture& pic, int size_px) {
  // Extent: everything that was anywhere, plus a margin.
  double lo_n = 1e9, hi_n = -1e9, lo_e = 1e9, hi_e = -1e9;
  auto grow = [&](double n, double e) {
    lo_n = std::min(lo_n, n), hi_n = std::max(hi_n, n);
    lo_e = std::min(lo_e, e), hi_e = std::max(hi_e, e);
  };
  for (const auto& p : pic.path) grow(p.drone.x(), p.drone.y());
  for (const auto& path : pic.animal_paths)
    for (const auto& p : path) grow(p.x(), p.y());
  for (const auto& b : pic.bushes) grow(b.pos.x(), b.pos.y());
  if (lo_n > hi_n) lo_n = -10, hi_n = 10, lo_e = -10, hi_e = 10;
  const double span = std::max({hi_n - lo_n, hi_e - lo_e, 20.0}) * 1.15;
  const double cn = 0.5 * (lo_n + hi_n), ce = 0.5 * (lo_e + hi_e);
  const double s = (size_px - 40) / span;  // px per metre
  auto px = [&](double n, double e) {
    return cv::Point(static_cast<int>(size_px / 2 + (e - ce) * s),
                     static_cast<int>(size_px / 2 - (n - cn) * s));
  };
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(200, 225, 230));
  for (const auto& b : pic.bushes) {
    cv::circle(img, px(b.pos.x(), b.pos.y()), std::max(2, static_cast<int>(b.radius_m * s)),
               cv::Scalar(60, 140, 70), cv::FILLED, cv::LINE_AA);
  }
  for (const auto& path : pic.animal_paths) {
    std::vector<cv::Point> pts;
    for (const auto& p : path) pts.push_back(px(p.x(), p.y()));
    if (pts.size() > 1) cv::polylines(img, pts, false, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  }
  for (const Animal& a : pic.animals_final) {
    const cv::Point c = px(a.pos.x(), a.pos.y());
    const double ang = -(M_PI / 2 - a.heading);  // image angle of the heading
    const cv::Size axes(std::max(3, static_cast<int>(0.5 * a.species.length_m * s)),
                        std::max(2, static_cast<int>(0.5 * a.species.width_m * s)));
    cv::ellipse(img, c, axes, ang * 180 / M_PI, 0, 360, cv::Scalar(40, 40, 40), cv::FILLED,
                cv::LINE_AA);
    const cv::Point tip = px(a.pos.x() + 0.9 * a.species.length_m * std::cos(a.heading),
                             a.pos.y() + 0.9 * a.species.length_m * std::sin(a.heading));
    cv::arrowedLine(img, c, tip, cv::Scalar(0, 0, 0), 1, cv::LINE_AA, 0, 0.4);
  }
  std::vector<cv::Point> dp;
  for (const auto& p : pic.path) dp.push_back(px(p.drone.x(), p.drone.y()));
  if (dp.size() > 1) cv::polylines(img, dp, false, cv::Scalar(200, 80, 20), 2, cv::LINE_AA);
  if (!dp.empty()) {
    cv::circle(img, dp.front(), 6, cv::Scalar(200, 80, 20), 2, cv::LINE_AA);
    cv::drawMarker(img, dp.back(), cv::Scalar(200, 80, 20), cv::MARKER_TRIANGLE_UP, 14, 2);
  }
  for (const auto& c : pic.captures) {
    const cv::Scalar col = c.usable ? cv::Scalar(0, 160, 0) : cv::Scalar(0, 0, 220);
    cv::line(img, px(c.drone.x(), c.drone.y()), px(c.animal.x(), c.animal.y()), col, 1,
             cv::LINE_AA);
    cv::drawMarker(img, px(c.drone.x(), c.drone.y()), col,
                   c.usable ? cv::MARKER_STAR : cv::MARKER_TILTED_CROSS, 12, 2);
  }
  for (const auto& v : pic.viewpoints) {
    const cv::Point c = px(v.pos.x(), v.pos.y());
    const cv::Scalar col(160, 40, 160);
    cv::circle(img, c, 7, col, 2, cv::LINE_AA);
    const char* f = v.flank == Pose::kLeft ? "L" : v.flank == Pose::kRight ? "R" : "?";
    cv::putText(img, f, c + cv::Point(9, 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, col, 1, cv::LINE_AA);
  }
  // Scale bar and legend.
  const double bar_m = span > 200 ? 50 : span > 60 ? 20 : 5;
  const cv::Point b0(20, size_px - 20), b1(20 + static_cast<int>(bar_m * s), size_px - 20);
  cv::line(img, b0, b1, cv::Scalar(0, 0, 0), 3);
  cv::putText(img, std::to_string(static_cast<int>(bar_m)) + " m", b0 + cv::Point(0, -8),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "N ^   drone path (blue), animals (dark, arrow = heading),", cv::Point(10, 20),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "captures: green star = usable, red x = not usable", cv::Point(10, 40),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!pic.viewpoints.empty()) {
    cv::putText(img, "planned viewpoints: purple circle, L/R = the flank it was for",
                cv::Point(10, 60), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  return img;
}

}  // namespace doac::sim
