// doac trace: run the detector (and pose classifier) over a video, an image or
// a folder of images and write a perception trace (media/trace.h), so missions
// can be replayed later without the models.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <memory>
#include <string>
#include <utility>

#include "apps/doac/command.h"
#include "batch/trace_video.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "media/trace.h"
#include "media/video_source.h"
#include "perception/cli_options.h"
#include "perception/perceiver.h"
#include "perception/pipeline.h"

namespace doac::app {
namespace cmd_trace {

struct TraceArgs {
  std::string source;
  std::string out;
  PerceptionOptions perception;
  int every_n = 1;
  int64_t max_frames = 0;
  bool quiet = false;
};

// One carriage-return line on stderr, only on a terminal.
class Progress {
 public:
  Progress(int64_t total, bool enabled) : total_(total), enabled_(enabled && isatty(2)) {}
  void Update(int64_t done, int64_t processed, double fps) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(200) && done != total_) return;
    last_ = now;
    if (total_ > 0) {
      const int width = 30;
      const int fill = static_cast<int>(width * done / total_);
      std::fprintf(stderr, "\r[%s%s] %lld/%lld frames, %lld processed, %.1f fps  ",
                   std::string(fill, '=').c_str(), std::string(width - fill, ' ').c_str(),
                   static_cast<long long>(done), static_cast<long long>(total_),
                   static_cast<long long>(processed), fps);
    } else {
      std::fprintf(stderr, "\r%lld frames, %lld processed, %.1f fps  ",
                   static_cast<long long>(done), static_cast<long long>(processed), fps);
    }
  }
  void Finish() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  int64_t total_;
  bool enabled_;
  std::chrono::steady_clock::time_point last_{};
};

void RunTrace(const TraceArgs& a) {
  if (a.every_n < 1) throw Error("--every-n " + std::to_string(a.every_n) + ": must be >= 1");
  if (a.max_frames < 0) throw Error("--max-frames: must be >= 0");
  RefuseOverwritingInput(a.out, {a.source}, "-o/--out");
  // The models load while the video opens.
  std::future<std::unique_ptr<Perceiver>> loading = StartLoadingPerceiver(a.perception);
  std::unique_ptr<VideoSource> src = OpenVideoSource(a.source);
  std::unique_ptr<Perceiver> perceiver = loading.get();

  TraceVideoOptions o;
  o.every_n = a.every_n;
  o.max_frames = a.max_frames;
  o.source_name = a.source;
  o.pipeline = PipelineFor(a.perception);
  o.model_files = {a.perception.detector_path, a.perception.pose_path};
  int64_t total = src->frame_count();
  if (a.max_frames > 0 && (total < 0 || total > a.max_frames)) total = a.max_frames;
  Progress progress(total, !a.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  o.progress = [&](const TraceVideoStats& st) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.Update(st.frames_read, st.processed, s > 0 ? st.processed / s : 0);
  };
  // The one trace loop (batch/trace_video.h): decoding runs ahead on its own thread.
  const TraceVideoStats st = TraceVideo(std::move(src), *perceiver, a.out, o);
  progress.Finish();
  if (!a.quiet) {
    std::fprintf(stderr,
                 "doac trace: %lld frames processed in %.1f s (%.2f frames/s, %s pipeline), %lld "
                 "detections -> %s\n",
                 static_cast<long long>(st.processed), st.seconds,
                 st.seconds > 0 ? st.processed / st.seconds : 0.0, a.perception.pipeline.c_str(),
                 static_cast<long long>(st.detections), a.out.c_str());
  }
}

void Setup(CLI::App& app) {
  auto args = std::make_shared<TraceArgs>();
  auto* sub = app.add_subcommand(
      "trace", "Run the models over a video, image or image folder and write a perception trace");
  sub->add_option("source", args->source, "video file, image, or folder of images")->required();
  sub->add_option("-o,--out", args->out, "trace file to write (JSON Lines)")->required();
  AddPerceptionFlags(sub, &args->perception, /*require_detector=*/true);
  sub->add_option("--every-n", args->every_n, "process every N-th frame (1, 1+N, ...)")
      ->capture_default_str();
  sub->add_option("--max-frames", args->max_frames,
                  "read at most this many source frames (0 = all)")
      ->capture_default_str();
  sub->add_flag("-q,--quiet", args->quiet, "no progress bar or summary");
  sub->callback([args] { RunTrace(*args); });
}

}  // namespace cmd_trace

DOAC_COMMAND(trace, cmd_trace::Setup);

}  // namespace doac::app
