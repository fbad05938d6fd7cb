// `doac batch INPUT --out RUN`: every video of a folder or manifest traced,
// replayed and captured into RUN/<video>/, split over the tasks of a Slurm
// array job (or --shard K/N), resumable; `--emit-sbatch job.sbatch` writes the
// array job that runs it. See src/batch/batch.h and docs/batch.md.
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "apps/doac/config_flags.h"
#include "batch/batch.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "perception/cli_options.h"

namespace doac::app {
namespace cmd_batch {

namespace fs = std::filesystem;

struct BatchArgs {
  std::string input;
  std::string out;
  std::string profile = "paper";
  std::string config;
  std::vector<std::string> sets;
  PerceptionOptions perception;
  int every_n = 1;
  std::string shard;
  bool no_images = false;
  // --emit-sbatch and the job's resources.
  std::string emit_sbatch;
  SbatchOptions sbatch;
  int array = 0;  // 0: not given, one task per video (--array itself is at least 1)
};

// Flags that shape the job script, not the work: left out of the task's command.
const std::set<std::string> kSbatchOnly = {"emit-sbatch", "array",     "cpus-per-task", "mem",
                                           "time",        "partition", "gpu",           "job-name",
                                           "shard",       "help"};
// Flags whose values are paths: made absolute in the task's command.
const std::set<std::string> kPathFlags = {"out", "config", "detector", "pose"};

std::string Abs(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

// The doac command each array task runs: this command's own flags (paths
// made absolute), less the job-script ones.
std::vector<std::string> TaskCommand(const CLI::App& sub, const BatchArgs& a) {
  std::vector<std::string> cmd = {fs::read_symlink("/proc/self/exe").string(), "batch",
                                  Abs(a.input)};
  bool threads = false, device = false;
  for (const CLI::Option* o : sub.get_options()) {
    if (o->count() == 0 || o->get_positional() || o->get_lnames().empty()) continue;
    const std::string name = o->get_lnames()[0];
    if (kSbatchOnly.count(name)) continue;
    threads |= name == "threads";
    device |= name == "device";
    if (o->get_expected_min() == 0) {  // a flag
      cmd.push_back("--" + name);
      continue;
    }
    for (const std::string& v : o->results()) {
      cmd.push_back("--" + name);
      cmd.push_back(kPathFlags.count(name) ? Abs(v) : v);
    }
  }
  if (!threads) {
    cmd.push_back("--threads");
    cmd.push_back(std::to_string(a.sbatch.cpus_per_task));
  }
  if (a.sbatch.gpu && !device) {
    cmd.push_back("--device");
    cmd.push_back("cuda");
  }
  return cmd;
}

void EmitSbatch(const CLI::App& sub, const BatchArgs& a) {
  const std::vector<BatchTask> tasks = ListBatchTasks(a.input);
  SbatchOptions o = a.sbatch;
  const int videos = static_cast<int>(tasks.size());
  o.array = a.array == 0 ? videos : std::min(a.array, videos);  // 0: --array not given
  if (a.array > videos) {
    std::fprintf(stderr, "batch: --array %d: only %d videos; writing %d array tasks\n", a.array,
                 videos, videos);
  }
  o.log_dir = Abs((fs::path(a.out) / "slurm-logs").string());
  if (o.log_dir.find_first_of(" \t\n'\"") != std::string::npos) {
    throw Error("--out " + a.out + ": sbatch can't take a log folder with spaces or quotes");
  }
  o.command = TaskCommand(sub, a);
  const std::string script = SbatchScript(o);
  MakeDirs(o.log_dir);  // Slurm does not create the output folder itself
  WriteFileAtomic(a.emit_sbatch, script);
  ::chmod(a.emit_sbatch.c_str(), 0755);
  std::printf(
      "wrote %s: %d array tasks over %d videos\n"
      "submit:    sbatch %s\n"
      "then:      doac summarize %s\n",
      a.emit_sbatch.c_str(), o.array, videos, a.emit_sbatch.c_str(), a.out.c_str());
}

// What decides the results; a run folder made with other values is refused.
Json ResultOptions(const BatchArgs& a, const Json& config) {
  const PerceptionOptions& p = a.perception;
  Json o = {{"profile", a.profile},
            {"config", config},
            {"detector", Abs(p.detector_path)},
            {"pose", p.pose_path.empty() ? "" : Abs(p.pose_path)},
            {"every_n", a.every_n},
            {"conf", p.conf_threshold},
            {"iou", p.iou_threshold},
            {"max_det", p.max_det},
            {"classes", p.classes},
            {"tiled", p.tiled},
            {"tile_overlap", p.tile_overlap},
            {"max_pose_crops", p.max_pose_crops},
            {"imgsz", p.detector_imgsz},
            {"names", p.detector_names},
            {"images", !a.no_images}};
  // Only when set, so that run folders made before the flag existed resume.
  if (p.pose_int8) o["pose_int8"] = true;
  if (p.pose_bf16) o["pose_bf16"] = true;
  if (p.precision != "auto") o["precision"] = p.precision;
  return o;
}

void RunBatchCommand(const CLI::App& sub, const BatchArgs& a) {
  if (a.every_n < 1) throw Error("--every-n " + std::to_string(a.every_n) + ": must be >= 1");
  if (!a.emit_sbatch.empty()) {
    EmitSbatch(sub, a);
    return;
  }
  BatchOptions o;
  o.input = a.input;
  o.out_dir = a.out;
  o.every_n = a.every_n;
  o.replay.profile = a.profile;
  o.replay.config = a.config.empty() ? Json::object() : LoadConfigFile(a.config);
  for (const std::string& s : a.sets) ApplyOverride(&o.replay.config, s);
  o.replay.perception = a.perception;
  o.replay.write_images = !a.no_images;
  o.options = ResultOptions(a, o.replay.config);
  o.shard = ResolveShard([](const char* v) { return std::getenv(v); }, a.shard);
  const BatchReport r = RunBatch(o);
  std::fprintf(stderr, "batch: shard %d/%d finished: %d done now, %d done before, %d failed\n",
               o.shard.k, o.shard.n, r.done, r.skipped, r.failed);
  if (r.failed > 0) {
    throw Error(std::to_string(r.failed) + " of this shard's " + std::to_string(r.mine) +
                " videos failed; each has " + a.out + "/<video>/failed.json (`doac summarize " +
                a.out + "` lists them)");
  }
}

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "batch",
      "Trace, replay and capture every video of a folder or manifest into RUN/<video>/,\n"
      "split over a Slurm array job (or --shard K/N) and resumable; --emit-sbatch writes the job");
  auto a = std::make_shared<BatchArgs>();
  sub->add_option("INPUT", a->input,
                  "folder (searched recursively), one video, or manifest (one path per line)")
      ->required();
  sub->add_option("--out", a->out, "run folder (RUN)")->required();
  sub->add_option("--profile", a->profile, "mission profile: paper or orbit")
      ->capture_default_str();
  AddConfigFlags(sub, &a->config, &a->sets);
  AddPerceptionFlags(sub, &a->perception, /*require_detector=*/true);
  sub->add_option("--every-n", a->every_n, "run the models on one frame in N (real timestamps)")
      ->capture_default_str();
  sub->add_option("--shard", a->shard,
                  "K/N when not under a Slurm array (SLURM_ARRAY_TASK_ID or SLURM_PROCID win)");
  sub->add_flag("--no-images", a->no_images, "capture records only, no JPEGs");
  sub->add_option("--emit-sbatch", a->emit_sbatch,
                  "write a Slurm array job script running this command, and exit");
  // 0 is refused like a negative count, not taken as "one per video".
  sub->add_option("--array", a->array, "with --emit-sbatch: array tasks (default: one per video)")
      ->check(Within(1, 1000000));
  sub->add_option("--cpus-per-task", a->sbatch.cpus_per_task, "with --emit-sbatch")
      ->capture_default_str();
  sub->add_option("--mem", a->sbatch.mem, "with --emit-sbatch: memory per task")
      ->capture_default_str();
  sub->add_option("--time", a->sbatch.time, "with --emit-sbatch: time limit per task")
      ->capture_default_str();
  sub->add_option("--partition", a->sbatch.partition, "with --emit-sbatch: partition");
  sub->add_flag("--gpu", a->sbatch.gpu, "with --emit-sbatch: --gres=gpu:1 (and --device cuda)");
  sub->add_option("--job-name", a->sbatch.job_name, "with --emit-sbatch")->capture_default_str();
  sub->callback([sub, a] { RunBatchCommand(*sub, *a); });
}

}  // namespace cmd_batch

DOAC_COMMAND(batch, cmd_batch::Setup);

}  // namespace doac::app
