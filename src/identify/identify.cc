#include "identify/identify.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/text.h"
#include "identify/union_find.h"

namespace doac {
namespace fs = std::filesystem;
namespace {

std::unique_ptr<Gallery> BuildGallery(const std::vector<Photo>& photos,
                                      const std::vector<Features>& feats,
                                      const GalleryConfig& cfg) {
  auto g = std::make_unique<Gallery>(cfg);
  for (size_t i = 0; i < photos.size(); ++i) {
    g->Add({photos[i].individual, photos[i].name, photos[i].flank, feats[i]});
  }
  g->Build();
  return g;
}

}  // namespace

Features PhotoFeatures(const Photo& p, const FeatureConfig& cfg) {
  const cv::Mat img = cv::imread(p.image_path, cv::IMREAD_COLOR);
  if (img.empty())
    throw Error(p.image_path + ": cannot decode the image (damaged or not an image)");
  return ExtractRootSift(img, p.box, cfg, p.image_path);
}

IdentifyResult IdentifyPhotos(const std::vector<Photo>& queries, const std::vector<Photo>& gallery,
                              const IdentifyConfig& cfg) {
  if (queries.empty()) throw Error("identify: no query photos");
  if (gallery.empty()) throw Error("identify: no gallery photos");
  // Query photo i against the gallery (or, `own`, against the other query
  // individuals), by keypoints or by embeddings.
  std::function<std::vector<Match>(size_t i, bool own, int k, const std::string& exclude)> match;
  std::vector<Features> qf, gf;
  std::vector<std::vector<float>> qe, ge;
  std::unique_ptr<Gallery> g, qg;
  std::unique_ptr<Embedder> model;
  const bool embed = !cfg.embedding.model.empty();
  if (embed) {
    model = LoadEmbedder(cfg.embedding.model, cfg.embedding.embedder);
    ge = EmbedPhotos(model.get(), gallery);
    qe = EmbedPhotos(model.get(), queries);
    match = [&](size_t i, bool own, int k, const std::string& exclude) {
      return IdentifyByEmbedding(own ? queries : gallery, own ? qe : ge, qe[i], queries[i].flank,
                                 cfg.embedding.min_similarity, k, exclude);
    };
  } else {
    for (const Photo& p : gallery) gf.push_back(PhotoFeatures(p, cfg.features));
    for (const Photo& p : queries) qf.push_back(PhotoFeatures(p, cfg.features));
    g = BuildGallery(gallery, gf, cfg.gallery);
    qg = BuildGallery(queries, qf, cfg.gallery);
    match = [&](size_t i, bool own, int k, const std::string& exclude) {
      return Identify(own ? *qg : *g, qf[i], queries[i].flank, cfg.matcher, k, exclude);
    };
  }
  IdentifyResult r;
  r.gallery_photos = static_cast<int>(gallery.size());
  {
    std::set<std::string> inds;
    for (const Photo& p : gallery) inds.insert(p.individual);
    r.gallery_individuals = static_cast<int>(inds.size());
  }

  // Against the gallery.
  for (size_t i = 0; i < queries.size(); ++i) {
    const std::vector<Match> ms = match(i, false, cfg.top_k, "");
    for (size_t k = 0; k < ms.size(); ++k) {
      MatchRow row{queries[i].name,
                   queries[i].individual,
                   queries[i].flank,
                   static_cast<int>(k) + 1,
                   ms[k],
                   ms[k].photo >= 0 ? gallery[ms[k].photo].name : ""};
      r.matches.push_back(std::move(row));
    }
  }
  std::map<std::string, size_t> first_row;  // query photo -> its rank-1 row
  for (size_t i = 0; i < r.matches.size(); ++i) {
    if (r.matches[i].rank == 1) first_row[r.matches[i].query] = i;
  }

  // The query's individuals against each other.
  UnionFind uf;
  std::map<std::pair<std::string, std::string>, int> link_inliers;
  for (const Photo& p : queries) uf.Add(p.individual);
  for (size_t i = 0; i < queries.size(); ++i) {
    for (const Match& m : match(i, true, cfg.matcher.verify_top, queries[i].individual)) {
      if (!m.verified) continue;
      uf.Union(queries[i].individual, m.individual);
      auto key = std::minmax(queries[i].individual, m.individual);
      int& best = link_inliers[{key.first, key.second}];
      best = std::max(best, embed ? static_cast<int>(std::lround(1000 * m.lnbnn)) : m.inliers);
    }
  }

  // Each merged individual, tied to the gallery.
  std::map<std::string, std::vector<size_t>> photos_of;  // root -> query photos
  for (size_t i = 0; i < queries.size(); ++i)
    photos_of[uf.Find(queries[i].individual)].push_back(i);
  for (const std::vector<std::string>& set : uf.Sets()) {
    MergedIndividual mi;
    mi.id = set.front();
    mi.members = set;
    const std::vector<size_t>& idx = photos_of[mi.id];
    mi.photos = static_cast<int>(idx.size());
    struct Tally {
      int votes = 0;
      double score = 0;
      int inliers = 0;
    };
    std::map<std::string, Tally> tally;
    for (size_t i : idx) {
      const auto it = first_row.find(queries[i].name);
      if (it == first_row.end()) continue;
      const Match& m = r.matches[it->second].match;
      if (!m.verified) continue;
      Tally& t = tally[m.individual];
      ++t.votes;
      t.score += m.score;
      t.inliers = std::max(t.inliers, m.inliers);
    }
    const Tally* best = nullptr;
    for (const auto& [ind, t] : tally) {
      if (!best || t.votes > best->votes || (t.votes == best->votes && t.score > best->score)) {
        best = &t;
        mi.gallery_individual = ind;
      }
    }
    std::string ev;
    if (best) {
      mi.supporting = best->votes;
      mi.best_inliers = best->inliers;
      for (size_t i : idx) {
        const auto it = first_row.find(queries[i].name);
        if (it == first_row.end()) continue;
        const Match& m = r.matches[it->second].match;
        if (m.verified && m.individual == mi.gallery_individual) {
          mi.best_score = std::max(mi.best_score, m.score);
        }
      }
      ev = std::to_string(best->votes) + " of " + std::to_string(mi.photos) + " photos match " +
           mi.gallery_individual + " at rank 1 (best " +
           (embed ? "similarity " + Fixed(mi.best_score, 3)
                  : std::to_string(best->inliers) + " inliers") +
           ")";
      if (tally.size() > 1) {
        ev += "; also matched:";
        for (const auto& [ind, t] : tally) {
          if (ind != mi.gallery_individual) ev += " " + ind + " (" + std::to_string(t.votes) + ")";
        }
      }
    } else {
      ev = "no verified gallery match in " + std::to_string(mi.photos) + " photos";
    }
    for (const auto& [pair, inl] : link_inliers) {
      if (uf.Find(pair.first) == mi.id) {
        ev += "; " + pair.first + " = " + pair.second + " (" +
              (embed ? "similarity " + Fixed(inl / 1000.0, 3) : std::to_string(inl) + " inliers") +
              ")";
      }
    }
    mi.evidence = ev;
    r.individuals.push_back(std::move(mi));
  }
  return r;
}

std::string MatchesCsv(const IdentifyResult& r) {
  std::string s =
      "query_capture,query_individual,flank,rank,gallery_individual,score,inliers,verified,lnbnn,"
      "gallery_photo\n";
  for (const MatchRow& m : r.matches) {
    s += CsvField(m.query) + "," + CsvField(m.query_individual) + "," + FlankGroupName(m.flank) +
         "," + std::to_string(m.rank) + "," + CsvField(m.match.individual) + "," +
         Fixed(m.match.score, 4) + "," + std::to_string(m.match.inliers) + "," +
         (m.match.verified ? "1" : "0") + "," + Fixed(m.match.lnbnn, 3) + "," +
         CsvField(m.gallery_photo) + "\n";
  }
  return s;
}

std::string IndividualsCsv(const IdentifyResult& r) {
  std::string s =
      "individual,members,photos,gallery_individual,supporting_photos,score,inliers,evidence\n";
  for (const MergedIndividual& m : r.individuals) {
    std::string members;
    for (const std::string& x : m.members) members += (members.empty() ? "" : " ") + x;
    s += CsvField(m.id) + "," + CsvField(members) + "," + std::to_string(m.photos) + "," +
         CsvField(m.gallery_individual) + "," + std::to_string(m.supporting) + "," +
         Fixed(m.best_score, 4) + "," + std::to_string(m.best_inliers) + "," +
         CsvField(m.evidence) + "\n";
  }
  return s;
}

void WriteIdentifyResult(const IdentifyResult& r, const std::string& out_dir) {
  if (out_dir.empty()) throw Error("--out: no output folder given");
  std::error_code ec;
  const fs::path out(out_dir);
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec))) {
    throw Error("--out " + out_dir + ": already exists and is not an empty folder");
  }
  const std::string matches = MatchesCsv(r), individuals = IndividualsCsv(r);
  const fs::path stage = out.string() + ".partial-" + std::to_string(::getpid());
  fs::remove_all(stage, ec);
  try {
    MakeDirs(stage.string());
    WriteFileAtomic((stage / "matches.csv").string(), matches);
    WriteFileAtomic((stage / "individuals.csv").string(), individuals);
    if (fs::exists(out, ec)) fs::remove(out, ec);  // an empty folder
    fs::rename(stage, out, ec);
    if (ec)
      throw Error("--out " + out_dir + ": cannot move the results into place: " + ec.message());
  } catch (...) {
    fs::remove_all(stage, ec);
    throw;
  }
}

}  // namespace doac
