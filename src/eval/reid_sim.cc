#include "eval/reid_sim.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text.h"
#include "sim/camera.h"
#include "sim/render.h"
#include "sim/scenario.h"
#include "sim/usable.h"

namespace doac {
namespace {

ReidCapture FromCapture(const SimCapture& c, FlankGroup flank) {
  ReidCapture r;
  r.animal_id = c.animal_id;
  r.usable = c.usable;
  r.flank_off_deg = std::abs(std::abs(c.rel_azimuth_deg) - 90.0);
  r.box_px = c.true_box.min_side();
  r.photo.name = c.image;
  r.photo.individual = "animal-" + std::to_string(c.animal_id);
  r.photo.flank = flank;
  r.photo.image_path = c.image;
  const Box& b = c.box;
  r.photo.box = cv::Rect(static_cast<int>(std::floor(b.x1)), static_cast<int>(std::floor(b.y1)),
                         static_cast<int>(std::ceil(b.x2) - std::floor(b.x1)),
                         static_cast<int>(std::ceil(b.y2) - std::floor(b.y1)));
  return r;
}

}  // namespace

std::vector<ReidCapture> GalleryCaptures(const SimEpisodeResult& r) {
  std::vector<ReidCapture> out;
  for (const SimCapture& c : r.captures) {
    if (c.animal_id < 0 || c.image.empty() || !c.usable) continue;
    out.push_back(FromCapture(c, FlankGroupOf(c.true_pose)));
  }
  return out;
}

std::vector<ReidCapture> QueryCaptures(const SimEpisodeResult& r) {
  std::vector<ReidCapture> out;
  for (const SimCapture& c : r.captures) {
    if (c.animal_id < 0 || c.image.empty()) continue;
    out.push_back(FromCapture(c, FlankGroupOf(c.reported_pose)));
  }
  return out;
}

ReidGallery::ReidGallery(std::vector<ReidCapture> photos, const IdentifyConfig& cfg)
    : photos_(std::move(photos)), cfg_(cfg), gallery_(std::make_unique<Gallery>(cfg.gallery)) {
  for (const ReidCapture& p : photos_) {
    gallery_->Add(
        {p.photo.individual, p.photo.name, p.photo.flank, PhotoFeatures(p.photo, cfg_.features)});
  }
  gallery_->Build();
}

ReidMetrics ReidGallery::Evaluate(const std::vector<ReidCapture>& queries) const {
  ReidMetrics m;
  m.gallery_photos = photos();
  m.gallery_individuals = gallery_->individuals();
  std::set<std::pair<std::string, FlankGroup>> held;
  for (const ReidCapture& p : photos_) held.insert({p.photo.individual, p.photo.flank});
  std::set<int> found;
  for (const ReidCapture& q : queries) {
    ReidQuery row;
    row.capture = q;
    for (FlankGroup g : ComparableGroups(q.photo.flank)) {
      row.in_gallery = row.in_gallery || held.count({q.photo.individual, g});
    }
    if (photos() > 0) {
      const Features f = PhotoFeatures(q.photo, cfg_.features);
      const std::vector<Match> ms = Identify(*gallery_, f, q.photo.flank, cfg_.matcher, 1);
      if (!ms.empty()) {
        row.rank1 = ms.front().individual;
        row.verified = ms.front().verified;
        row.score = ms.front().score;
        row.inliers = ms.front().inliers;
      }
    }
    row.correct = !row.rank1.empty() && row.rank1 == q.photo.individual;
    ++m.queries;
    if (q.usable) ++m.usable;
    if (row.in_gallery) {
      ++m.in_gallery;
      if (q.usable) ++m.usable_in_gallery;
      if (row.correct) {
        ++m.correct;
        if (q.usable) ++m.usable_correct;
      }
    }
    if (row.identified()) {
      ++m.identified;
      if (q.usable) ++m.usable_identified;
      found.insert(q.animal_id);
    } else if (row.verified) {
      ++m.wrong_verified;
    }
    m.rows.push_back(std::move(row));
  }
  m.individuals_identified = static_cast<int>(found.size());
  return m;
}

std::vector<ReidCapture> SweepCaptures(const Json& config, uint64_t seed,
                                       const std::vector<ReidCapture>& gallery,
                                       const ReidSweep& sweep, const std::string& dir) {
  std::set<std::pair<int, FlankGroup>> held;
  for (const ReidCapture& g : gallery) {
    if (g.photo.flank == FlankGroup::kLeft || g.photo.flank == FlankGroup::kRight)
      held.insert({g.animal_id, g.photo.flank});
  }
  const sim::World w(sim::WorldConfigFromConfig(config), seed);
  const sim::Camera cam(CameraFromConfig(config));
  const sim::UsableCriteria usable = sim::UsableFromConfig(config);
  std::mt19937_64 rng(seed ^ 0x5EEBull);
  std::uniform_real_distribution<double> unit(0, 1);
  MakeDirs(dir);
  std::vector<ReidCapture> out;
  for (const auto& [id, flank] : held) {
    if (id < 0 || id >= static_cast<int>(w.animals().size())) continue;
    const sim::Animal& a = w.animals()[id];
    const bool right = flank == FlankGroup::kRight;
    const double H = a.species.height_m;
    for (double off0 : sweep.off_deg) {
      for (double px0 : sweep.box_px) {
        const double off = off0 + 7.5 * unit(rng), want = px0 + 100 * unit(rng);
        // Seen from the animal, the camera is at bearing heading +- (90 + off).
        const double side = right ? 1 : -1, toward = unit(rng) < 0.5 ? 1 : -1;
        const double bearing = a.heading + side * (M_PI / 2 + toward * off * M_PI / 180);
        const double dep = sweep.depression_deg * M_PI / 180;
        // The box's smaller side is about the body's height (or its
        // foreshortened length) over the distance; refined by projection.
        double dist = 1.2 * H * cam.focal_px() / want;
        sim::DroneState d = w.drone();
        d.vel.setZero(), d.gust.setZero();
        Box box;
        for (int it = 0; it < 4; ++it) {
          const Eigen::Vector3d centre(a.pos.x(), a.pos.y(), -0.6 * H);
          d.pos =
              centre + dist * Eigen::Vector3d(std::cos(dep) * std::cos(bearing),
                                              std::cos(dep) * std::sin(bearing), -std::sin(dep));
          d.yaw = std::atan2(-std::sin(bearing), -std::cos(bearing));
          d.gimbal_pitch_deg = -sweep.depression_deg;
          double x1 = 1e9, y1 = 1e9, x2 = -1e9, y2 = -1e9;
          for (const Eigen::Vector3d& p : sim::Camera::BodyCorners(a)) {
            Eigen::Vector2d q;
            if (!cam.Project(d, p, &q)) continue;
            x1 = std::min(x1, q.x()), y1 = std::min(y1, q.y());
            x2 = std::max(x2, q.x()), y2 = std::max(y2, q.y());
          }
          box = Box{static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2),
                    static_cast<float>(y2)};
          dist *= box.min_side() / want;
        }
        if (box.x1 < 0 || box.y1 < 0 || box.x2 > cam.config().width || box.y2 > cam.config().height)
          continue;  // would be cut by the frame edge
        char name[96];
        std::snprintf(name, sizeof name, "/sweep_a%d_%s_off%04.1f_px%03.0f.jpg", id,
                      right ? "right" : "left", off, box.min_side());
        const std::string path = dir + name;
        std::vector<uchar> jpg;
        cv::imencode(".jpg", sim::RenderView(cam, d, {a}, {}), jpg, {cv::IMWRITE_JPEG_QUALITY, 95});
        WriteFileAtomic(path,
                        std::string_view(reinterpret_cast<const char*>(jpg.data()), jpg.size()));
        SimCapture c;
        c.animal_id = id;
        c.image = path;
        c.box = c.true_box = box;
        c.rel_azimuth_deg = side * (90 - toward * off);
        c.true_pose = c.reported_pose = right ? Pose::kRight : Pose::kLeft;
        c.usable = off <= usable.flank_tolerance_deg && box.w() >= usable.min_box_w_px &&
                   box.h() >= usable.min_box_h_px;
        out.push_back(FromCapture(c, flank));
      }
    }
  }
  return out;
}

SimReid SummarizeReid(const std::vector<ReidMetrics>& flights) {
  SimReid r;
  r.measured = !flights.empty();
  r.flights = static_cast<int>(flights.size());
  int correct = 0, usable_correct = 0, identified = 0, usable_identified = 0, individuals = 0;
  for (const ReidMetrics& m : flights) {
    r.gallery_photos = m.gallery_photos, r.gallery_individuals = m.gallery_individuals;
    r.queries += m.queries, r.in_gallery += m.in_gallery;
    r.usable += m.usable, r.usable_in_gallery += m.usable_in_gallery;
    correct += m.correct, usable_correct += m.usable_correct;
    r.wrong_verified += m.wrong_verified;
    individuals += m.individuals_identified;
    for (const ReidQuery& q : m.rows) {
      if (!q.in_gallery || !q.identified()) continue;
      ++identified;
      usable_identified += q.capture.usable;
    }
  }
  auto share = [](int k, int n) { return n ? static_cast<double>(k) / n : -1.0; };
  r.rank1 = share(correct, r.in_gallery);
  r.usable_rank1 = share(usable_correct, r.usable_in_gallery);
  r.identified_share = share(identified, r.in_gallery);
  r.usable_identified_share = share(usable_identified, r.usable_in_gallery);
  r.identified_per_flight = r.flights ? static_cast<double>(individuals) / r.flights : 0;
  return r;
}

std::string ReidBinsMarkdown(const std::vector<ReidQuery>& rows) {
  constexpr double kAngleBin = 7.5, kBoxBin = 100;
  constexpr int kAngleBins = 12, kBoxBins = 10;  // 0..90 degrees; 0..1000+ px
  struct Cell {
    int n = 0, identified = 0, correct = 0;
  };
  std::vector<std::vector<Cell>> grid(kAngleBins, std::vector<Cell>(kBoxBins));
  std::vector<Cell> by_angle(kAngleBins), by_box(kBoxBins);
  for (const ReidQuery& q : rows) {
    if (!q.in_gallery) continue;
    const int a = std::min(kAngleBins - 1, static_cast<int>(q.capture.flank_off_deg / kAngleBin));
    const int b = std::min(kBoxBins - 1, static_cast<int>(q.capture.box_px / kBoxBin));
    for (Cell* c : {&grid[a][b], &by_angle[a], &by_box[b]}) {
      ++c->n;
      c->identified += q.identified();
      c->correct += q.correct;
    }
  }
  auto share = [](const Cell& c) {
    return c.n ? Fixed(static_cast<double>(c.identified) / c.n, 2) + " (" + std::to_string(c.n) +
                     ")"
               : std::string("-");
  };
  auto angle_name = [&](int a) {
    return a == kAngleBins - 1 ? ">= " + Fixed(a * kAngleBin, 1)
                               : Fixed(a * kAngleBin, 1) + "-" + Fixed((a + 1) * kAngleBin, 1);
  };
  auto box_name = [&](int b) {
    return b == kBoxBins - 1 ? ">= " + std::to_string(static_cast<int>(b * kBoxBin))
                             : std::to_string(static_cast<int>(b * kBoxBin)) + "-" +
                                   std::to_string(static_cast<int>((b + 1) * kBoxBin));
  };
  std::string s =
      "Share of queries identified (right individual at rank 1, verified), with the number "
      "of queries in brackets; queries whose individual and flank are in the gallery only.\n\n"
      "| flank offset (deg) | identified | rank-1 |\n|---|---|---|\n";
  for (int a = 0; a < kAngleBins; ++a) {
    if (!by_angle[a].n) continue;
    s += "| " + angle_name(a) + " | " + share(by_angle[a]) + " | " +
         Fixed(static_cast<double>(by_angle[a].correct) / by_angle[a].n, 2) + " |\n";
  }
  s += "\n| box, smaller side (px) | identified | rank-1 |\n|---|---|---|\n";
  for (int b = 0; b < kBoxBins; ++b) {
    if (!by_box[b].n) continue;
    s += "| " + box_name(b) + " | " + share(by_box[b]) + " | " +
         Fixed(static_cast<double>(by_box[b].correct) / by_box[b].n, 2) + " |\n";
  }
  s += "\n| flank offset \\ box (px) |";
  std::vector<int> used;
  for (int b = 0; b < kBoxBins; ++b) {
    if (by_box[b].n) used.push_back(b), s += " " + box_name(b) + " |";
  }
  s += "\n|---|";
  for (size_t i = 0; i < used.size(); ++i) s += "---|";
  s += "\n";
  for (int a = 0; a < kAngleBins; ++a) {
    if (!by_angle[a].n) continue;
    s += "| " + angle_name(a) + " |";
    for (int b : used) s += " " + share(grid[a][b]) + " |";
    s += "\n";
  }
  return s;
}

std::string ReidCsvHeader() {
  return "policy,image,animal_id,flank,usable,flank_off_deg,box_px,in_gallery,rank1,correct,"
         "verified,score,inliers\n";
}

std::string ReidCsvRows(const std::string& policy, const std::vector<ReidQuery>& rows) {
  std::string s;
  for (const ReidQuery& q : rows) {
    const ReidCapture& c = q.capture;
    s += policy + "," + c.photo.image_path + "," + std::to_string(c.animal_id) + "," +
         FlankGroupName(c.photo.flank) + "," + (c.usable ? "1" : "0") + "," +
         Fixed(c.flank_off_deg, 1) + "," + Fixed(c.box_px, 0) + "," + (q.in_gallery ? "1" : "0") +
         "," + q.rank1 + "," + (q.correct ? "1" : "0") + "," + (q.verified ? "1" : "0") + "," +
         Fixed(q.score, 4) + "," + std::to_string(q.inliers) + "\n";
  }
  return s;
}

}  // namespace doac
