// Frames from anything a drone or an archive provides: a video file
// (OpenCV/FFmpeg), one image, a folder of images (sorted by name), a camera
// device index ("0") or a network stream (rtsp://, rtmp://, http://, udp://).
//
// Recorded sources give every frame, as fast as the caller reads, unless
// `realtime` paces them at the source's own frame rate. Live sources can run
// in `latest_only` mode: a background thread keeps decoding and Read returns
// only the newest frame, counting the ones skipped, so a slow model never
// works on stale video.
#ifndef DOAC_MEDIA_VIDEO_SOURCE_H_
#define DOAC_MEDIA_VIDEO_SOURCE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace doac {

struct VideoFrame {
  cv::Mat bgr;        // 8-bit BGR
  int64_t index = 0;  // from 1, in source order (counts skipped frames too)
  double t = 0;       // seconds: (index-1)/fps for files, wall time since open for live
};

struct VideoSourceOptions {
  bool realtime = false;     // pace reads at the source's frame rate
  bool latest_only = false;  // threaded: Read returns only the newest frame
  double image_fps = 30.0;   // frame rate assumed for images and image folders
  // Receives the one-line damage report at the end of a damaged file or
  // folder (see DecodeStats). Default: stderr.
  std::function<void(const std::string&)> log;
};

// How much of a recorded source could be decoded. A video file whose decoder
// fails mid-way is read on past the damage (the frames after it keep their
// true indices); at the end, when fewer frames were decoded than the
// container declares, one line is logged:
//   "DJI_0042.MP4: damaged video: decoded 25 of the 30 frames its container
//    declares (1 damaged stretch skipped)"
// An image folder skips the images it cannot read in the same way.
struct DecodeStats {
  int64_t expected = -1;  // frames the container (or folder) declares; -1: unknown
  int64_t decoded = 0;    // frames Read returned
  int64_t damaged = 0;    // stretches of undecodable frames skipped
  bool at_end = false;    // Read has reached the end of the source
};

class VideoSource {
 public:
  virtual ~VideoSource() = default;
  // Reads the next frame; false at the end (or when a live stream closes).
  // Damage in a file is decoded past where possible (DecodeStats); nothing
  // crashes.
  virtual bool Read(VideoFrame* frame) = 0;
  // Reads frame `index` (from 1) of a seekable source (file, folder):
  // used to fetch capture images while replaying a trace. False when the
  // frame does not exist or the source can't seek.
  virtual bool ReadAt(int64_t index, VideoFrame* frame) = 0;
  virtual double fps() const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int64_t frame_count() const = 0;  // -1 when unknown (live)
  virtual int64_t dropped() const = 0;      // frames skipped in latest_only mode
  virtual bool live() const = 0;
  virtual const std::string& name() const = 0;
  // Frames declared vs decoded so far (recorded sources; live ones report
  // what they decoded).
  virtual DecodeStats decode_stats() const { return {}; }
};

// Opens `uri`. Throws doac::Error naming it when it does not exist, is not a
// regular file (a device such as /dev/zero, a pipe), can't be opened or
// decoded, or yields no frame.
std::unique_ptr<VideoSource> OpenVideoSource(const std::string& uri,
                                             const VideoSourceOptions& opts = {});

// True when `path` names an image file by extension (.jpg, .png, ...).
bool IsImagePath(const std::string& path);

}  // namespace doac

#endif  // DOAC_MEDIA_VIDEO_SOURCE_H_
