#include "batch/trace_video.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <utility>

#include "core/error.h"
#include "media/prefetch_source.h"
#include "media/trace.h"
#include "media/video_source.h"
#include "perception/model_error.h"

namespace doac {

TraceVideoStats TraceVideo(std::unique_ptr<VideoSource> source, Perceiver& perceiver,
                           const std::string& trace_path, const TraceVideoOptions& opts) {
  if (opts.every_n < 1) {
    throw Error("--every-n " + std::to_string(opts.every_n) + ": must be at least 1");
  }
  if (opts.max_frames < 0) throw Error("--max-frames: must be >= 0");
  const auto t0 = std::chrono::steady_clock::now();
  if (!source) throw Error("trace: no source");
  const std::string video = source->name();
  PrefetchSource src(std::move(source), {opts.every_n, opts.prefetch});

  TraceHeader header;
  header.source = opts.source_name.empty() ? video : opts.source_name;
  header.width = src.width();
  header.height = src.height();
  header.fps = src.fps();
  const std::vector<std::string>& classes = perceiver.DetClasses();
  for (size_t i = 0; i < classes.size(); ++i) header.det_classes[static_cast<int>(i)] = classes[i];
  header.precision = PrecisionJsonIfKnown(perceiver.precision_report());
  TraceWriter writer(trace_path, header);

  TraceVideoStats stats;
  stats.frame_count = src.frame_count();
  struct Meta {
    int64_t index = 0;
    double t = 0;
  };
  PerceptionPipeline<Meta> pipe(&perceiver, opts.pipeline);
  pipe.StartFeeder([&](Meta* m, cv::Mat* bgr) {
    VideoFrame f;
    if (!src.Read(&f)) return false;
    if (opts.max_frames > 0 && f.index > opts.max_frames) return false;
    m->index = f.index;
    m->t = f.t;
    *bgr = std::move(f.bgr);
    return true;
  });
  PerceptionPipeline<Meta>::Item it;
  while (pipe.Pop(&it)) {
    if (!it.error.empty()) {
      throw Error(video + ": frame " + std::to_string(it.meta.index) + ": " +
                  ModelErrorLine(opts.model_files, it.error));
    }
    writer.Write(it.meta.index, it.meta.t, it.dets);
    ++stats.processed;
    stats.detections += static_cast<int64_t>(it.dets.size());
    stats.frames_read = it.meta.index;
    if (opts.progress) opts.progress(stats);
  }
  if (pipe.feeder_error()) std::rethrow_exception(pipe.feeder_error());
  writer.Close();
  stats.decode = src.decode_stats();
  // Frames every_n skipped after the last kept one were decoded too.
  const int64_t decoded = src.decoded();
  stats.frames_read = opts.max_frames > 0 ? std::min(decoded, opts.max_frames) : decoded;
  if (stats.processed == 0) throw Error(video + ": no frame was processed");
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace doac
