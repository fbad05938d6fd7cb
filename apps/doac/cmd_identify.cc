// `doac identify QUERY... --gallery G --out DIR`: which known individuals
// the captures of a flight show, by their coat patterns (HotSpotter-style
// RootSIFT + LNBNN + RANSAC; docs/identify.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "identify/identify.h"

namespace doac::app {
namespace cmd_identify {

struct Args {
  std::vector<std::string> queries;
  std::string gallery, out;
  int top_k = 5;
  int min_inliers = MatcherConfig{}.min_inliers;
  std::string model, device = "cpu";
  double min_similarity = EmbeddingConfig{}.min_similarity;
};

void Setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "identify", "Match the captures of runs against a gallery of known individuals");
  sub->add_option("QUERY", a->queries,
                  "run folders (replay, sim, fly --out), capture records or image folders")
      ->required();
  sub->add_option("--gallery", a->gallery,
                  "run folder, doac export (coco or wildbook) or folder of "
                  "<individual>_<flank>_*.jpg")
      ->required();
  sub->add_option("--out", a->out, "output folder (created; must not hold anything)")->required();
  sub->add_option("--top-k", a->top_k, "gallery individuals listed per query photo (default 5)");
  sub->add_option("--min-inliers", a->min_inliers,
                  "RANSAC inliers a match needs (default " + std::to_string(a->min_inliers) + ")");
  sub->add_option("--model", a->model,
                  "TorchScript embedding model (e.g. an exported MegaDescriptor): cosine "
                  "similarity of its embeddings instead of RootSIFT keypoints");
  sub->add_option("--min-similarity", a->min_similarity,
                  "with --model: the cosine similarity a match needs (default 0.5)");
  sub->add_option("--device", a->device, "with --model: cpu, cuda or cuda:N (default cpu)");
  sub->callback([a] {
    if (!(a->min_similarity >= -1 && a->min_similarity <= 1)) {
      throw Error("--min-similarity " + std::to_string(a->min_similarity) + ": must be in [-1, 1]");
    }
    if (a->top_k < 1) throw Error("--top-k " + std::to_string(a->top_k) + ": must be at least 1");
    if (a->min_inliers < 4) {
      throw Error("--min-inliers " + std::to_string(a->min_inliers) +
                  ": must be at least 4 (a homography needs 4 points)");
    }
    std::vector<std::string> inputs = a->queries;
    inputs.push_back(a->gallery);
    RefuseOverwritingInput(a->out, inputs, "--out");
    IdentifyConfig cfg;
    cfg.top_k = a->top_k;
    cfg.matcher.min_inliers = a->min_inliers;
    cfg.embedding.model = a->model;
    cfg.embedding.min_similarity = a->min_similarity;
    cfg.embedding.embedder.device = a->device;
    const std::vector<Photo> gallery = ReadGalleryPhotos(a->gallery);
    const std::vector<Photo> queries = ReadQueryPhotos(a->queries);
    const IdentifyResult r = IdentifyPhotos(queries, gallery, cfg);
    WriteIdentifyResult(r, a->out);
    int tied = 0;
    for (const MergedIndividual& m : r.individuals) tied += m.gallery_individual.empty() ? 0 : 1;
    std::printf("identify: %zu query photos against %d photos of %d gallery individuals\n",
                queries.size(), r.gallery_photos, r.gallery_individuals);
    std::printf("identify: %zu query individuals, %d of them in the gallery\n",
                r.individuals.size(), tied);
    std::printf("  %s/matches.csv\n  %s/individuals.csv\n", a->out.c_str(), a->out.c_str());
  });
}

}  // namespace cmd_identify

DOAC_COMMAND(identify, cmd_identify::Setup);

}  // namespace doac::app
