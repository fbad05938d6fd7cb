// Capture records: nothing a mission decides to keep is ever lost or half
// written. Each capture becomes three files in the capture folder:
//
//   <stem>.jpg       the full frame, with GPS / altitude / time in its EXIF
//   <stem>_crop.jpg  the animal's box (clipped to the frame)
//   <stem>.json      the record: frame, time, box, pose, probabilities,
//                    confidence, reason, track id, telemetry, config digest;
//                    for re-identification the mission id and individual
//                    key, flank, quality score and the animal's position
//
// where <stem> is "capture_<frame, 6 digits>" plus "_id<track>" when the
// target has a track id. Each file is written atomically (temp + rename), the
// JSON last, so a JSON file means its images are complete.
#ifndef DOAC_MEDIA_CAPTURE_WRITER_H_
#define DOAC_MEDIA_CAPTURE_WRITER_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "media/capture_quality.h"

namespace doac {

// Where the photographed animal stood (mission/ground_position.h).
struct AnimalFix {
  double lat_deg = 0, lon_deg = 0;
  double uncertainty_m = 0;  // one-sigma radius
  double range_m = 0;        // horizontal drone-to-animal distance
};

// What one capture is about. The mission's CaptureDecision plus context.
struct CaptureRecord {
  std::string source;   // video / trace / stream the frame came from
  std::string profile;  // mission profile that decided it
  int64_t frame_idx = 0;
  double t = 0;        // seconds into the source
  std::string reason;  // "ratio_threshold", "abs_500x500", "timeout_best_effort", ...
  Box box;
  float conf = 0;
  int cls = 0;
  std::string cls_name;  // detector class name when known
  int track_id = -1;
  // The herd roster's individual (mission/herd_roster.h), which outlives
  // its tracks; -1 without a roster (the track id stands for it).
  int individual_id = -1;
  // False for an opportunistic capture: the animal qualified while another
  // was the target. Absent in records written before herd surveys.
  std::optional<bool> target;
  std::optional<Pose> pose;        // smoothed pose at capture
  std::optional<PoseProbs> probs;  // canonical order
  int frame_width = 0, frame_height = 0;
  std::optional<Telemetry> telemetry;
  std::string config_digest;  // ConfigDigest(config)
  // The models' precision (PrecisionJson, core/precision.h); null = not known.
  Json precision;
  // For re-identification (issue 13); empty / absent when the front end
  // does not know them.
  std::string mission_id;               // the mission; individual key = mission_id + "/" + track_id
  std::optional<Pose> flank;            // the capture goal this frame is for
  std::optional<QualityScore> quality;  // media/capture_quality.h
  std::optional<AnimalFix> animal;      // the animal's ground position
  std::string time_utc;                 // exposure time, ISO-8601 UTC
  std::string detector;                 // detector name and version
  // "<mission_id>/<individual_id>" with a roster, else
  // "<mission_id>/<track_id>"; "" without a mission id or either.
  std::string IndividualKey() const;
};

// The files of one capture (image paths empty when no frame was given).
struct CaptureFiles {
  std::string frame_jpg, crop_jpg, json;
};

struct CaptureWriterOptions {
  std::string dir;  // capture folder (created on first write)
  int jpeg_quality = 95;
  bool async = false;    // write on a background thread (live flight)
  size_t max_queue = 8;  // async: Write blocks while this many are waiting
};

class CaptureWriter {
 public:
  explicit CaptureWriter(CaptureWriterOptions opts);
  // Flushes every queued capture (async mode) before returning.
  ~CaptureWriter();
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;

  // Writes one capture. `frame` (BGR) may be empty: then only the JSON record
  // is written (replay of a trace without its video). The frame is copied in
  // async mode, so the caller may reuse it. Returns the paths the files get.
  // Sync mode throws doac::Error on failure; async mode reports the first
  // failure from the next Write or Flush.
  CaptureFiles Write(const CaptureRecord& rec, const cv::Mat& frame);
  // Waits until every queued capture is on disk; throws the first async error.
  void Flush();
  int64_t written() const;  // captures fully written so far

  // The record as JSON (what <stem>.json holds).
  static Json RecordJson(const CaptureRecord& rec, const CaptureFiles& files);
  // "capture_000045" or "capture_000045_id3".
  static std::string Stem(const CaptureRecord& rec);
  // The paths Write gives `rec`'s files (images only `with_images`).
  CaptureFiles PathsFor(const CaptureRecord& rec, bool with_images) const;

 private:
  struct Job {
    CaptureRecord rec;
    cv::Mat frame;
    CaptureFiles files;
  };
  void WriteNow(const Job& job);
  void Run();
  void RethrowLocked();

  CaptureWriterOptions opts_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> queue_;
  bool busy_ = false, stop_ = false;
  std::string error_;
  int64_t written_ = 0;
  std::thread worker_;
};

// --- EXIF (exiv2) ---------------------------------------------------------

// Puts GPS (decimal degrees -> degree/minute/second rationals with N/S, E/W
// refs), altitude (GPSAltitude + GPSAltitudeRef, above sea level when known,
// else relative) and time (DateTimeOriginal from telemetry.utc, else
// `fallback_time` "YYYY:MM:DD HH:MM:SS") into the EXIF of the JPEG `path`.
// Throws doac::Error naming the file.
void WriteExif(const std::string& path, const std::optional<Telemetry>& telemetry,
               const std::string& fallback_time = "");

// What ReadExif finds in a JPEG (tests, `doac` users checking a capture).
struct ExifInfo {
  bool has_gps = false;
  double lat_deg = 0, lon_deg = 0;  // signed by the refs
  bool has_alt = false;
  double alt_m = 0;  // signed by GPSAltitudeRef
  std::string datetime_original;
};
ExifInfo ReadExif(const std::string& path);

// Decimal degrees -> (degrees, minutes, seconds) as EXIF rationals
// "d/1 m/1 s/10000" (exposed for tests).
std::string DegreesToExifRational(double abs_deg);

}  // namespace doac

#endif  // DOAC_MEDIA_CAPTURE_WRITER_H_
