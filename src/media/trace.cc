#include "media/trace.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>

#include "core/config.h"
#include "core/error.h"

namespace doac {
namespace {

// Maps file slots to canonical poses; throws `what` when names are not 8
// distinct poses.
std::array<int, kNumPoses> PoseMapping(const std::vector<std::string>& names,
                                       const std::string& where) {
  std::array<int, kNumPoses> map{};
  if (names.empty()) {
    for (int i = 0; i < kNumPoses; ++i) map[i] = i;
    return map;
  }
  if (names.size() != kNumPoses) {
    throw Error(where + ": pose_classes must list 8 names, got " + std::to_string(names.size()));
  }
  std::set<int> seen;
  for (int i = 0; i < kNumPoses; ++i) {
    const auto p = ParsePose(names[i]);
    if (!p) throw Error(where + ": pose_classes: unknown pose \"" + names[i] + "\"");
    if (!seen.insert(static_cast<int>(*p)).second) {
      throw Error(where + ": pose_classes: \"" + names[i] + "\" listed twice");
    }
    map[i] = static_cast<int>(*p);
  }
  return map;
}

// Shortest text that reads back as the same float; null when not finite.
void AppendNumber(std::string* s, double v) {
  if (!std::isfinite(v)) {
    s->append("null");
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  s->append(buf);
}

double Num(const Json& j, const std::string& where) {
  if (!j.is_number()) throw Error(where + " must be a number");
  return j.get<double>();
}

// A number, or NaN for null (what a NaN/Infinity literal was repaired to).
double NumOrNan(const Json& j, const std::string& where) {
  if (j.is_null()) return std::nan("");
  return Num(j, where);
}

// `line` with NaN and Infinity literals outside strings ("nan", "-nan",
// "NaN", "inf", "-Infinity", ...; not JSON, but what printf writes) replaced
// by null. False when there were none.
bool RepairNonFiniteLiterals(const std::string& line, std::string* out) {
  out->clear();
  out->reserve(line.size());
  bool in_string = false, changed = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_string) {
      out->push_back(c);
      if (c == '\\' && i + 1 < line.size()) {
        out->push_back(line[++i]);
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out->push_back(c);
      continue;
    }
    size_t j = i;
    if ((c == '-' || c == '+') && j + 1 < line.size()) ++j;
    if (std::isalpha(static_cast<unsigned char>(line[j]))) {
      size_t k = j;
      while (k < line.size() && std::isalpha(static_cast<unsigned char>(line[k]))) ++k;
      std::string word = line.substr(j, k - j);
      for (char& w : word) w = static_cast<char>(std::tolower(static_cast<unsigned char>(w)));
      if (word == "nan" || word == "inf" || word == "infinity") {
        if (k < line.size() && line[k] == '(') {  // "-nan(ind)"
          const size_t close = line.find(')', k);
          if (close != std::string::npos) k = close + 1;
        }
        out->append("null");
        changed = true;
        i = k - 1;
        continue;
      }
    }
    out->push_back(c);
  }
  return changed;
}

std::string FormatLimit(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Header "width"/"height": absent, null or 0 (unknown: taken from the video),
// else an integer in [kTraceMinSide, kTraceMaxSide], checked before it is
// narrowed (4294968576 must not wrap to 1280).
int FrameSide(const Json& j, const char* key, const std::string& where) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return 0;
  const std::string bad = where + ": \"" + key + "\": " + it->dump();
  const std::string range = " (an integer in " + std::to_string(kTraceMinSide) + ".." +
                            std::to_string(kTraceMaxSide) + "; 0 or absent: unknown)";
  if (!it->is_number_integer()) throw Error(bad + " is not a frame side" + range);
  if (it->is_number_unsigned() ? it->get<uint64_t>() > static_cast<uint64_t>(kTraceMaxSide)
                               : it->get<int64_t>() > kTraceMaxSide) {
    throw Error(bad + " is too large a frame side" + range);
  }
  const int64_t v = it->get<int64_t>();
  if (v == 0) return 0;
  if (v < kTraceMinSide) throw Error(bad + " is too small a frame side" + range);
  return static_cast<int>(v);
}

}  // namespace

std::string TraceHeaderLine(const TraceHeader& h) {
  Json j = Json::object();
  j["doac_trace"] = h.version;
  j["source"] = h.source;
  j["width"] = h.width;
  j["height"] = h.height;
  j["fps"] = h.fps;
  Json names = Json::array();
  if (h.pose_classes.empty()) {
    for (Pose p : AllPoses()) names.push_back(PoseName(p));
  } else {
    for (const auto& n : h.pose_classes) names.push_back(n);
  }
  j["pose_classes"] = names;
  Json det = Json::object();
  for (const auto& [id, name] : h.det_classes) det[std::to_string(id)] = name;
  j["det_classes"] = det;
  if (!h.precision.is_null()) j["precision"] = h.precision;
  return j.dump();
}

TraceWriter::TraceWriter(const std::string& path, const TraceHeader& header) : header_(header) {
  file_to_canon_ = PoseMapping(header.pose_classes, path);
  out_ = LineWriter(path, TraceHeaderLine(header_));
}

void TraceWriter::Write(int64_t frame, double t, const std::vector<Detection>& dets) {
  // Written by hand: a few times faster than building a Json per frame.
  std::string s = "{\"frame\": " + std::to_string(frame) + ", \"t\": ";
  AppendNumber(&s, t);
  s += ", \"detections\": [";
  for (size_t i = 0; i < dets.size(); ++i) {
    const Detection& d = dets[i];
    if (i) s += ", ";
    s += "{\"xyxy\": [";
    AppendNumber(&s, d.box.x1);
    s += ", ";
    AppendNumber(&s, d.box.y1);
    s += ", ";
    AppendNumber(&s, d.box.x2);
    s += ", ";
    AppendNumber(&s, d.box.y2);
    s += "], \"conf\": ";
    AppendNumber(&s, d.conf);
    s += ", \"cls\": " + std::to_string(d.cls);
    if (d.pose) {
      s += ", \"pose\": [";
      for (int k = 0; k < kNumPoses; ++k) {
        if (k) s += ", ";
        AppendNumber(&s, (*d.pose)[file_to_canon_[k]]);
      }
      s += "]";
    }
    s += "}";
  }
  s += "]}";
  out_.WriteLine(s);
}

void TraceWriter::Write(const TraceFrame& f) { Write(f.frame, f.t, f.detections); }

void TraceWriter::Close() { out_.Close(); }

TraceReader::TraceReader(const std::string& path, Log log)
    : path_(path), log_(std::move(log)), sanitizer_(path, log_), in_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a folder, not a trace");
  if (!in_) throw Error(path + ": cannot open trace");
  while (std::getline(in_, line_)) {
    ++line_no_;
    if (line_.find_first_not_of(" \t\r") != std::string::npos) break;
  }
  const std::string where = path + ":" + std::to_string(line_no_);
  if (line_no_ == 0 || line_.find_first_not_of(" \t\r") == std::string::npos) {
    throw Error(path + ": empty trace (no header line)");
  }
  Json j;
  try {
    j = Json::parse(line_);
  } catch (const Json::exception& e) {
    throw Error(where + ": header is not JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("doac_trace")) {
    throw Error(where + ": not a doac trace (no \"doac_trace\" header)");
  }
  try {
    // Compared as JSON before any narrowing (found by fuzz/trace_read_fuzz:
    // a version of 1e105 was converted to int).
    const Json& version = j.at("doac_trace");
    if (!version.is_number_integer() || version != 1) {
      throw Error(where + ": unsupported trace version " + version.dump());
    }
    header_.version = 1;
    header_.source = j.value("source", std::string());
    header_.width = FrameSide(j, "width", where);
    header_.height = FrameSide(j, "height", where);
    if ((header_.width == 0) != (header_.height == 0)) {
      throw Error(where + ": frame size " + std::to_string(header_.width) + "x" +
                  std::to_string(header_.height) +
                  ": give both \"width\" and \"height\" or neither");
    }
    if (j.contains("fps") && !j.at("fps").is_null()) {
      const Json& fps = j.at("fps");
      const double v = fps.is_number() ? fps.get<double>() : std::nan("");
      if (!(v == 0 || (v >= kTraceMinFps && v <= kTraceMaxFps))) {
        throw Error(where + ": \"fps\": " + fps.dump() + " is not a frame rate in [" +
                    FormatLimit(kTraceMinFps) + ", " + FormatLimit(kTraceMaxFps) +
                    "] (0 or absent: unknown)");
      }
      header_.fps = v;
    }
    if (j.contains("pose_classes")) {
      header_.pose_classes = j.at("pose_classes").get<std::vector<std::string>>();
    }
    if (j.contains("det_classes")) {
      for (const auto& [k, v] : j.at("det_classes").items()) {
        header_.det_classes[std::stoi(k)] = v.get<std::string>();
      }
    }
    if (j.contains("precision") && j.at("precision").is_object())
      header_.precision = j["precision"];
  } catch (const Json::exception& e) {
    throw Error(where + ": bad header field: " + e.what());
  } catch (const std::logic_error&) {
    throw Error(where + ": det_classes keys must be class ids");
  }
  file_to_canon_ = PoseMapping(header_.pose_classes, where);
}

void TraceReader::Warn(const std::string& line) const {
  if (log_) {
    log_(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

bool TraceReader::Next(TraceFrame* f) {
  while (!torn_ && std::getline(in_, line_)) {
    ++line_no_;
    if (line_.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path_ + ":" + std::to_string(line_no_);
    Json j;
    try {
      j = Json::parse(line_);
    } catch (const Json::exception& e) {
      std::string repaired;
      bool ok = false;
      if (RepairNonFiniteLiterals(line_, &repaired)) {
        try {
          j = Json::parse(repaired);
          ok = true;
        } catch (const Json::exception&) {
        }
      }
      if (!ok) {
        if (in_.eof()) {  // the last line, without its newline: a torn write
          torn_ = true;
          Warn(where + ": torn last line (no newline: the write was interrupted); replaying the " +
               std::to_string(frames_read_) + " frames before it");
          break;
        }
        std::string why = e.what();
        const size_t colon = why.find("]");
        if (colon != std::string::npos) why = why.substr(colon + 2);  // drop "[json.exception..]"
        throw Error(where + ": not a JSON line: " + why);
      }
    }
    if (!j.is_object()) throw Error(where + ": expected a JSON object");
    auto fit = j.find("frame");
    if (fit == j.end() || !fit->is_number_integer()) {
      throw Error(where + ": \"frame\" must be an integer");
    }
    if (fit->is_number_unsigned() &&
        fit->get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
      throw Error(where + ": \"frame\" " + fit->dump() + " is out of range (at most " +
                  std::to_string(std::numeric_limits<int64_t>::max()) + ")");
    }
    f->frame = fit->get<int64_t>();
    if (f->frame < 1) throw Error(where + ": frames count from 1");
    if (f->frame <= last_frame_) {
      throw Error(where + ": frame " + std::to_string(f->frame) + " after frame " +
                  std::to_string(last_frame_) + " (frames must increase)");
    }
    last_frame_ = f->frame;
    const double derived_t = header_.fps > 0 ? (f->frame - 1) / header_.fps : 0;
    auto tit = j.find("t");
    f->t = derived_t;
    if (tit != j.end()) {
      const double t = NumOrNan(*tit, where + ": \"t\"");
      if (std::isfinite(t) && t >= 0 && t <= 1e7) {
        f->t = t;
      } else {
        sanitizer_.Count("frame time", "non-finite, negative or beyond 1e7 s");
      }
    }
    if (frames_read_ > 0 && f->t < last_t_) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.9g s after %.9g s", f->t, last_t_);
      throw Error(where + ": frame " + std::to_string(f->frame) + ": \"t\" " + buf +
                  " (time must not decrease)");
    }
    last_t_ = f->t;
    f->detections.clear();
    auto dit = j.find("detections");
    if (dit != j.end()) {
      if (!dit->is_array()) throw Error(where + ": \"detections\" must be an array");
      f->detections.reserve(dit->size());
      int n = 0;
      for (const Json& dj : *dit) {
        ++n;
        const std::string dw = where + ": detection " + std::to_string(n);
        if (!dj.is_object()) throw Error(dw + ": expected an object");
        Detection d;
        auto b = dj.find("xyxy");
        if (b == dj.end() || !b->is_array() || b->size() != 4) {
          throw Error(dw + ": \"xyxy\" must be 4 numbers");
        }
        float xyxy[4];
        for (int q = 0; q < 4; ++q) {
          const Json& v = (*b)[q];
          if (!v.is_number() && !v.is_null()) throw Error(dw + ": \"xyxy\" must be 4 numbers");
          xyxy[q] = static_cast<float>(NumOrNan(v, dw));
        }
        d.box = {xyxy[0], xyxy[1], xyxy[2], xyxy[3]};
        auto c = dj.find("conf");
        if (c == dj.end()) throw Error(dw + ": missing \"conf\"");
        d.conf = static_cast<float>(NumOrNan(*c, dw + ": \"conf\""));
        auto k = dj.find("cls");
        if (k != dj.end() && !k->is_null()) {
          if (!k->is_number_integer()) throw Error(dw + ": \"cls\" must be an integer");
          const int64_t cls = k->get<int64_t>();
          if (cls < 0 || cls > 1000000 ||
              (k->is_number_unsigned() && k->get<uint64_t>() > 1000000u)) {
            sanitizer_.Count("detection", "class id outside [0, 1e6]");
            continue;
          }
          d.cls = static_cast<int>(cls);
        }
        auto p = dj.find("pose");
        if (p != dj.end() && !p->is_null()) {
          if (!p->is_array() || p->size() != kNumPoses) {
            throw Error(dw + ": \"pose\" must be 8 probabilities");
          }
          PoseProbs probs{};
          for (int i = 0; i < kNumPoses; ++i) {
            const Json& v = (*p)[i];
            if (!v.is_number() && !v.is_null()) {
              throw Error(dw + ": \"pose\" must be 8 probabilities");
            }
            probs[file_to_canon_[i]] = static_cast<float>(NumOrNan(v, dw));
          }
          d.pose = probs;
        }
        f->detections.push_back(std::move(d));
      }
    }
    sanitizer_.Clean(&f->detections, header_.width, header_.height);
    ++frames_read_;
    return true;
  }
  if (in_.bad()) throw Error(path_ + ": read failed");
  sanitizer_.ReportOnce();
  return false;
}

std::vector<TraceFrame> ReadTrace(const std::string& path, TraceHeader* header,
                                  TraceReader::Log log) {
  TraceReader r(path, std::move(log));
  if (header) *header = r.header();
  std::vector<TraceFrame> frames;
  TraceFrame f;
  while (r.Next(&f)) frames.push_back(f);
  return frames;
}

}  // namespace doac
