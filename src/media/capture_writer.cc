#include "media/capture_writer.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/sanitize.h"

// exiv2 0.27 still hands out std::auto_ptr; keep its deprecation noise out.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>

namespace doac {
namespace {

// exiv2 0.27 is not fully thread-safe (shared tag tables, XMP toolkit);
// captures are rare, so one lock costs nothing.
std::mutex& ExivMutex() {
  static std::mutex mu;
  return mu;
}

std::string ExifDateTime(const std::string& iso, std::string* subsec) {
  // "2023-01-05T10:12:33.123" -> "2023:01:05 10:12:33" (+ subsec "123").
  if (iso.size() < 19) return "";
  std::string s = iso.substr(0, 19);
  s[4] = ':';
  s[7] = ':';
  s[10] = ' ';
  if (subsec && iso.size() > 20 && (iso[19] == '.' || iso[19] == ',')) {
    *subsec = iso.substr(20);
    while (!subsec->empty() && !std::isdigit(static_cast<unsigned char>(subsec->back()))) {
      subsec->pop_back();
    }
  }
  return s;
}

// What of a telemetry sample goes into EXIF: values failing a range check are
// left out, and `omitted` says why (the JSON record carries it).
struct ExifTelemetry {
  bool gps = false;
  double lat_deg = 0, lon_deg = 0;
  bool alt = false;
  double alt_m = 0;
  std::string alt_source = "none";  // "alt_abs_m", "alt_rel_m" or "none"
  std::string utc;                  // "" when none or not a calendar time
  Json omitted = Json::object();    // key ("gps", "altitude", "time") -> why
};

// "lon_deg 999 outside [-180, 180]" or "alt_abs_m is not finite".
std::string OutOfRange(const std::string& key, double v, const std::string& range) {
  if (!std::isfinite(v)) return key + " is not finite";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return key + " " + buf + " outside " + range;
}

ExifTelemetry ExifTelemetryOf(const Telemetry& t) {
  ExifTelemetry e;
  if (t.has_gps) {
    if (!(std::isfinite(t.lat_deg) && std::abs(t.lat_deg) <= 90)) {
      e.omitted["gps"] = OutOfRange("lat_deg", t.lat_deg, "[-90, 90]");
    } else if (!(std::isfinite(t.lon_deg) && std::abs(t.lon_deg) <= 180)) {
      e.omitted["gps"] = OutOfRange("lon_deg", t.lon_deg, "[-180, 180]");
    } else {
      e.gps = true;
      e.lat_deg = t.lat_deg;
      e.lon_deg = t.lon_deg;
    }
  }
  if (e.gps) {
    // Above sea level when the source knows it (DJI abs_alt), else the
    // height above take-off (the JSON record says which).
    const bool abs = std::isfinite(t.alt_abs_m) && t.alt_abs_m != 0;
    const double alt = abs ? t.alt_abs_m : t.alt_rel_m;
    const char* key = abs ? "alt_abs_m" : "alt_rel_m";
    if (std::isfinite(alt) && alt >= -1000 && alt <= 20000) {
      e.alt = true;
      e.alt_m = alt;
      e.alt_source = key;
    } else {
      e.omitted["altitude"] = OutOfRange(key, alt, "[-1000, 20000] m");
    }
  }
  if (!t.utc.empty()) {
    if (IsCalendarTime(t.utc)) {
      e.utc = t.utc;
    } else {
      e.omitted["time"] = "\"" + t.utc + "\" is not a calendar time";
    }
  }
  return e;
}

// The JPEG bytes with EXIF added, in memory (written to disk atomically by
// the caller).
std::string AddExif(const std::string& jpeg, const std::string& origin,
                    const std::optional<Telemetry>& tel, const std::string& fallback_time) {
  const ExifTelemetry et = tel ? ExifTelemetryOf(*tel) : ExifTelemetry();
  std::lock_guard<std::mutex> lock(ExivMutex());
  try {
    Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(
        reinterpret_cast<const Exiv2::byte*>(jpeg.data()), static_cast<long>(jpeg.size()));
    if (image.get() == nullptr) throw Error(origin + ": not an image exiv2 can write");
    image->readMetadata();
    Exiv2::ExifData& exif = image->exifData();
    exif["Exif.Image.Software"] = "doac";
    if (et.gps) {
      exif["Exif.GPSInfo.GPSVersionID"] = "2 3 0 0";
      exif["Exif.GPSInfo.GPSMapDatum"] = "WGS-84";
      exif["Exif.GPSInfo.GPSLatitudeRef"] = et.lat_deg < 0 ? "S" : "N";
      exif["Exif.GPSInfo.GPSLatitude"] = DegreesToExifRational(std::abs(et.lat_deg));
      exif["Exif.GPSInfo.GPSLongitudeRef"] = et.lon_deg < 0 ? "W" : "E";
      exif["Exif.GPSInfo.GPSLongitude"] = DegreesToExifRational(std::abs(et.lon_deg));
      if (et.alt) {
        exif["Exif.GPSInfo.GPSAltitudeRef"] = et.alt_m < 0 ? "1" : "0";
        exif["Exif.GPSInfo.GPSAltitude"] =
            std::to_string(static_cast<long long>(std::llround(std::abs(et.alt_m) * 1000))) +
            "/1000";
      }
    }
    std::string subsec;
    std::string when = ExifDateTime(et.utc, &subsec);
    if (when.empty() && IsCalendarTime(fallback_time)) when = fallback_time;
    if (!when.empty()) {
      exif["Exif.Photo.DateTimeOriginal"] = when;
      exif["Exif.Image.DateTime"] = when;
      if (!subsec.empty()) exif["Exif.Photo.SubSecTimeOriginal"] = subsec;
    }
    image->writeMetadata();
    Exiv2::BasicIo& io = image->io();
    io.seek(0, Exiv2::BasicIo::beg);
    Exiv2::DataBuf buf = io.read(static_cast<long>(io.size()));
    return std::string(reinterpret_cast<const char*>(buf.pData_), static_cast<size_t>(buf.size_));
  } catch (const Exiv2::AnyError& e) {
    throw Error(origin + ": cannot write EXIF: " + e.what());
  }
}

std::string EncodeJpeg(const cv::Mat& img, int quality, const std::string& origin) {
  std::vector<uchar> buf;
  if (!cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw Error(origin + ": JPEG encoding failed");
  }
  return std::string(reinterpret_cast<const char*>(buf.data()), buf.size());
}

Json TelemetryJson(const Telemetry& t) {
  Json j = Json::object();
  j["t"] = t.t;
  if (t.has_gps) {
    j["lat_deg"] = t.lat_deg;
    j["lon_deg"] = t.lon_deg;
  }
  // An unknown altitude (NaN: failed a range check) is left out, not 0 m.
  if (std::isfinite(t.alt_abs_m)) j["alt_abs_m"] = t.alt_abs_m;
  if (std::isfinite(t.alt_rel_m)) j["alt_rel_m"] = t.alt_rel_m;
  if (t.has_local) {
    j["ned_m"] = {t.north_m, t.east_m, t.down_m};
    j["ned_vel_mps"] = {t.vn, t.ve, t.vd};
  }
  j["yaw_rad"] = t.yaw_rad;
  j["gimbal_pitch_deg"] = t.gimbal_pitch_deg;
  j["battery_frac"] = t.battery_frac;
  if (!t.utc.empty()) j["time"] = t.utc;
  const ExifTelemetry et = ExifTelemetryOf(t);
  j["exif_altitude"] = et.alt_source;
  // What the image's EXIF leaves out, and why (values failing range checks).
  if (!et.omitted.empty()) j["exif_omitted"] = et.omitted;
  return j;
}

std::string NowExif() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &tm);
  return buf;
}

}  // namespace

std::string DegreesToExifRational(double abs_deg) {
  abs_deg = std::abs(abs_deg);
  long long d = static_cast<long long>(std::floor(abs_deg));
  const double rem_min = (abs_deg - static_cast<double>(d)) * 60.0;
  long long m = static_cast<long long>(std::floor(rem_min));
  long long s = std::llround((rem_min - static_cast<double>(m)) * 60.0 * 10000.0);
  if (s >= 600000) {  // rounding carried into the next minute
    s -= 600000;
    if (++m == 60) {
      m = 0;
      ++d;
    }
  }
  return std::to_string(d) + "/1 " + std::to_string(m) + "/1 " + std::to_string(s) + "/10000";
}

void WriteExif(const std::string& path, const std::optional<Telemetry>& telemetry,
               const std::string& fallback_time) {
  WriteFileAtomic(path, AddExif(ReadFile(path), path, telemetry, fallback_time));
}

ExifInfo ReadExif(const std::string& path) {
  std::lock_guard<std::mutex> lock(ExivMutex());
  ExifInfo info;
  try {
    Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(path);
    image->readMetadata();
    const Exiv2::ExifData& exif = image->exifData();
    auto dms = [&](const char* key, double* out) {
      auto it = exif.findKey(Exiv2::ExifKey(key));
      if (it == exif.end() || it->count() != 3) return false;
      double v = 0, scale = 1;
      for (long i = 0; i < 3; ++i) {
        const Exiv2::Rational r = it->toRational(i);
        if (r.second == 0) return false;
        v += static_cast<double>(r.first) / r.second / scale;
        scale *= 60;
      }
      *out = v;
      return true;
    };
    auto str = [&](const char* key) {
      auto it = exif.findKey(Exiv2::ExifKey(key));
      return it == exif.end() ? std::string() : it->toString();
    };
    double lat, lon;
    if (dms("Exif.GPSInfo.GPSLatitude", &lat) && dms("Exif.GPSInfo.GPSLongitude", &lon)) {
      info.has_gps = true;
      info.lat_deg = str("Exif.GPSInfo.GPSLatitudeRef") == "S" ? -lat : lat;
      info.lon_deg = str("Exif.GPSInfo.GPSLongitudeRef") == "W" ? -lon : lon;
    }
    auto alt = exif.findKey(Exiv2::ExifKey("Exif.GPSInfo.GPSAltitude"));
    if (alt != exif.end()) {
      const Exiv2::Rational r = alt->toRational(0);
      if (r.second != 0) {
        info.has_alt = true;
        info.alt_m = static_cast<double>(r.first) / r.second;
        if (str("Exif.GPSInfo.GPSAltitudeRef") == "1") info.alt_m = -info.alt_m;
      }
    }
    info.datetime_original = str("Exif.Photo.DateTimeOriginal");
  } catch (const Exiv2::AnyError& e) {
    throw Error(path + ": cannot read EXIF: " + e.what());
  }
  return info;
}

// --- CaptureWriter ----------------------------------------------------------

CaptureWriter::CaptureWriter(CaptureWriterOptions opts) : opts_(std::move(opts)) {
  if (opts_.dir.empty()) throw Error("capture writer: no capture folder given");
  if (opts_.max_queue < 1) opts_.max_queue = 1;
  if (opts_.async) worker_ = std::thread([this] { Run(); });
}

CaptureWriter::~CaptureWriter() {
  if (worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();  // the worker drains the queue before it exits
    if (!error_.empty()) std::fprintf(stderr, "doac: error: %s\n", error_.c_str());
  }
}

std::string CaptureWriter::Stem(const CaptureRecord& rec) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "capture_%06lld", static_cast<long long>(rec.frame_idx));
  std::string s = buf;
  if (rec.track_id >= 0) s += "_id" + std::to_string(rec.track_id);
  return s;
}

CaptureFiles CaptureWriter::PathsFor(const CaptureRecord& rec, bool with_images) const {
  const std::string base = (std::filesystem::path(opts_.dir) / Stem(rec)).string();
  CaptureFiles f;
  if (with_images) {
    f.frame_jpg = base + ".jpg";
    f.crop_jpg = base + "_crop.jpg";
  }
  f.json = base + ".json";
  return f;
}

Json CaptureWriter::RecordJson(const CaptureRecord& r, const CaptureFiles& files) {
  auto name = [](const std::string& p) {
    return p.empty() ? Json() : Json(std::filesystem::path(p).filename().string());
  };
  Json j = Json::object();
  j["source"] = r.source;
  j["profile"] = r.profile;
  j["frame"] = r.frame_idx;
  j["time_s"] = r.t;
  j["reason"] = r.reason;
  j["box"] = {{"x1", r.box.x1}, {"y1", r.box.y1}, {"x2", r.box.x2},
              {"y2", r.box.y2}, {"w", r.box.w()}, {"h", r.box.h()}};
  j["frame_size"] = {r.frame_width, r.frame_height};
  j["conf"] = r.conf;
  j["cls"] = r.cls;
  j["cls_name"] = r.cls_name;
  j["track_id"] = r.track_id;
  j["individual_id"] = r.individual_id >= 0 ? Json(r.individual_id) : Json();
  j["target"] = r.target ? Json(*r.target) : Json();
  j["pose"] = r.pose ? Json(PoseName(*r.pose)) : Json();
  if (r.probs) {
    Json p = Json::object();
    for (Pose q : AllPoses()) p[PoseName(q)] = (*r.probs)[static_cast<int>(q)];
    j["probabilities"] = p;
  } else {
    j["probabilities"] = Json();
  }
  j["telemetry"] = r.telemetry ? TelemetryJson(*r.telemetry) : Json();
  j["config_digest"] = r.config_digest;
  j["files"] = {{"frame", name(files.frame_jpg)}, {"crop", name(files.crop_jpg)}};
  j["mission_id"] = r.mission_id;
  j["individual"] = r.IndividualKey();
  j["flank"] = r.flank ? Json(PoseName(*r.flank)) : Json();
  j["quality"] = r.quality ? QualityJson(*r.quality) : Json();
  j["animal"] = r.animal ? Json{{"lat_deg", r.animal->lat_deg},
                                {"lon_deg", r.animal->lon_deg},
                                {"uncertainty_m", r.animal->uncertainty_m},
                                {"range_m", r.animal->range_m}}
                         : Json();
  j["time_utc"] = r.time_utc;
  j["detector"] = r.detector;
  if (!r.precision.is_null()) j["precision"] = r.precision;
  return j;
}

std::string CaptureRecord::IndividualKey() const {
  if (mission_id.empty()) return "";
  if (individual_id >= 0) return mission_id + "/" + std::to_string(individual_id);
  if (track_id < 0) return "";
  return mission_id + "/" + std::to_string(track_id);
}

void CaptureWriter::WriteNow(const Job& job) {
  const CaptureRecord& r = job.rec;
  CaptureFiles files = job.files;
  if (!job.frame.empty()) {
    const std::string full = EncodeJpeg(job.frame, opts_.jpeg_quality, files.frame_jpg);
    WriteFileAtomic(files.frame_jpg,
                    AddExif(full, files.frame_jpg, r.telemetry, r.telemetry ? "" : NowExif()));
    const Box c = r.box.Clipped(job.frame.cols, job.frame.rows);
    const int x1 = static_cast<int>(std::floor(c.x1)), y1 = static_cast<int>(std::floor(c.y1));
    const int x2 = std::min(job.frame.cols, static_cast<int>(std::ceil(c.x2)));
    const int y2 = std::min(job.frame.rows, static_cast<int>(std::ceil(c.y2)));
    if (x2 > x1 && y2 > y1) {
      const cv::Mat crop = job.frame(cv::Rect(x1, y1, x2 - x1, y2 - y1));
      WriteFileAtomic(files.crop_jpg, EncodeJpeg(crop, opts_.jpeg_quality, files.crop_jpg));
    } else {
      files.crop_jpg.clear();  // a box outside the frame has no crop
    }
  }
  // The record last: its presence means the images are complete.
  WriteFileAtomic(files.json, RecordJson(r, files).dump(2) + "\n");
}

CaptureFiles CaptureWriter::Write(const CaptureRecord& rec, const cv::Mat& frame) {
  Job job{rec, cv::Mat(), PathsFor(rec, !frame.empty())};
  if (!opts_.async) {
    job.frame = frame;
    WriteNow(job);
    std::lock_guard<std::mutex> lock(mu_);
    ++written_;
    return job.files;
  }
  job.frame = frame.clone();
  std::unique_lock<std::mutex> lock(mu_);
  RethrowLocked();
  cv_.wait(lock, [&] { return queue_.size() < opts_.max_queue; });
  queue_.push_back(std::move(job));
  cv_.notify_all();
  return queue_.back().files;
}

void CaptureWriter::Flush() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return queue_.empty() && !busy_; });
  RethrowLocked();
}

int64_t CaptureWriter::written() const {
  std::lock_guard<std::mutex> lock(mu_);
  return written_;
}

void CaptureWriter::RethrowLocked() {
  if (error_.empty()) return;
  const std::string e = error_;
  error_.clear();
  throw Error(e);
}

void CaptureWriter::Run() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stop_ and drained
    Job job = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    cv_.notify_all();
    lock.unlock();
    std::string err;
    try {
      WriteNow(job);
    } catch (const std::exception& e) {
      err = e.what();
    }
    lock.lock();
    busy_ = false;
    if (err.empty()) {
      ++written_;
    } else if (error_.empty()) {
      error_ = err;
    }
    cv_.notify_all();
  }
}

}  // namespace doac

#pragma GCC diagnostic pop
