// `doac replay SOURCE... --out DIR`: what the drone would have done on
// recorded video (with the models) or on perception traces (no models).
#include <memory>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "apps/doac/config_flags.h"
#include "core/config.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "eval/replay.h"
#include "perception/cli_options.h"

namespace doac::app {
namespace cmd_replay {

struct ReplayArgs {
  std::vector<std::string> sources;
  std::string out;
  std::string profile = "paper";
  std::string config;
  std::vector<std::string> sets;
  PerceptionOptions perception;  // for videos
  int jobs = 1;
  std::string shard;
  bool no_images = false;
};

void Run(const ReplayArgs& a) {
  ReplayOptions o;
  o.out_dir = a.out;
  o.profile = a.profile;
  o.config = a.config.empty() ? Json::object() : LoadConfigFile(a.config);
  for (const std::string& s : a.sets) ApplyOverride(&o.config, s);
  o.perception = a.perception;
  o.jobs = a.jobs;
  if (!a.shard.empty()) ParseShard(a.shard, &o.shard_k, &o.shard_n);
  o.write_images = !a.no_images;
  Replay(a.sources, o);
}

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "replay",
      "Replay the mission over recorded video or perception traces (*.jsonl) and write\n"
      "events.csv, capture records and summary.csv (the paper's Table 1) under --out");
  auto a = std::make_shared<ReplayArgs>();
  sub->add_option("SOURCE", a->sources, "videos, image folders or traces (*.jsonl)")->required();
  sub->add_option("--out", a->out, "output folder")->required();
  sub->add_option("--profile", a->profile, "mission profile: paper or orbit")
      ->capture_default_str();
  AddConfigFlags(sub, &a->config, &a->sets);
  // The models, for videos (a trace needs none).
  AddPerceptionFlags(sub, &a->perception, /*require_detector=*/false);
  sub->add_option("--jobs", a->jobs, "sources replayed in parallel")
      ->capture_default_str()
      ->check(Within(1, 1024));
  sub->add_option("--shard", a->shard,
                  "K/N: take sources K, K+N, K+2N, ... (K from 0), e.g. $SLURM_ARRAY_TASK_ID/8");
  sub->add_flag("--no-images", a->no_images, "capture records only, no JPEGs");
  sub->callback([a] { Run(*a); });
}

}  // namespace cmd_replay

DOAC_COMMAND(replay, cmd_replay::Setup);

}  // namespace doac::app
