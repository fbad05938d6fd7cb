#include "core/sanitize.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace doac {

PerceptionSanitizer::PerceptionSanitizer(std::string origin, Log log)
    : origin_(std::move(origin)), log_(std::move(log)) {}

PerceptionSanitizer::~PerceptionSanitizer() { ReportOnce(); }

std::string PerceptionSanitizer::CheckDetection(const Detection& d, int width, int height) {
  const Box& b = d.box;
  if (!std::isfinite(b.x1) || !std::isfinite(b.y1) || !std::isfinite(b.x2) ||
      !std::isfinite(b.y2)) {
    return "non-finite box";
  }
  const float limit = std::max(1e5f, 16.f * static_cast<float>(std::max(width, height)));
  if (std::abs(b.x1) > limit || std::abs(b.y1) > limit || std::abs(b.x2) > limit ||
      std::abs(b.y2) > limit) {
    return "absurd box";
  }
  if (!(b.x2 > b.x1) || !(b.y2 > b.y1)) return "inverted or empty box";
  if (!std::isfinite(d.conf) || d.conf < 0.f || d.conf > 1.f) return "conf not in [0, 1]";
  if (d.cls < 0) return "negative class id";
  return "";
}

bool PerceptionSanitizer::IsProbabilities(const PoseProbs& probs) {
  double sum = 0;
  for (float p : probs) {
    if (!std::isfinite(p) || p < 0.f || p > 1.f) return false;
    sum += p;
  }
  return sum > 0.9 && sum < 1.1;
}

void PerceptionSanitizer::Clean(std::vector<Detection>* dets, int width, int height) {
  size_t kept = 0;
  for (size_t i = 0; i < dets->size(); ++i) {
    Detection& d = (*dets)[i];
    const std::string why = CheckDetection(d, width, height);
    if (!why.empty()) {
      std::lock_guard<std::mutex> l(mu_);
      ++counts_["detection"][why];
      continue;
    }
    if (d.pose && !IsProbabilities(*d.pose)) {
      std::lock_guard<std::mutex> l(mu_);
      ++counts_["pose vector"]["not probabilities"];
      d.pose.reset();
    }
    if (kept != i) (*dets)[kept] = std::move(d);
    ++kept;
  }
  dets->resize(kept);
}

void PerceptionSanitizer::Count(const std::string& what, const std::string& reason) {
  std::lock_guard<std::mutex> l(mu_);
  ++counts_[what][reason];
}

int64_t PerceptionSanitizer::dropped() const {
  std::lock_guard<std::mutex> l(mu_);
  int64_t n = 0;
  for (const auto& [what, reasons] : counts_) {
    for (const auto& [reason, count] : reasons) n += count;
  }
  return n;
}

std::string PerceptionSanitizer::Report() const {
  std::lock_guard<std::mutex> l(mu_);
  if (counts_.empty()) return "";
  std::string s = origin_ + ": dropped ";
  bool first_what = true;
  for (const auto& [what, reasons] : counts_) {
    int64_t total = 0;
    for (const auto& [reason, count] : reasons) total += count;
    if (!first_what) s += " and ";
    first_what = false;
    s += std::to_string(total) + " " + what + (total == 1 ? "" : "s") + " (";
    bool first = true;
    for (const auto& [reason, count] : reasons) {
      if (!first) s += ", ";
      first = false;
      s += std::to_string(count) + " " + reason;
    }
    s += ")";
  }
  return s;
}

void PerceptionSanitizer::ReportOnce() {
  const std::string r = Report();
  {
    std::lock_guard<std::mutex> l(mu_);
    if (reported_ || r.empty()) return;
    reported_ = true;
  }
  if (log_) {
    log_(r);
  } else {
    std::fprintf(stderr, "%s\n", r.c_str());
  }
}

bool IsCalendarTime(const std::string& iso) {
  if (iso.size() < 19) return false;
  for (size_t k : {0, 1, 2, 3, 5, 6, 8, 9, 11, 12, 14, 15, 17, 18}) {
    if (iso[k] < '0' || iso[k] > '9') return false;
  }
  auto num = [&](size_t at, size_t len) { return std::stoi(iso.substr(at, len)); };
  const int y = num(0, 4), mo = num(5, 2), d = num(8, 2), h = num(11, 2), mi = num(14, 2),
            se = num(17, 2);
  static const int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (y < 1970 || y > 2200 || mo < 1 || mo > 12 || d < 1 || h > 23 || mi > 59 || se > 60) {
    return false;
  }
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return d <= kDays[mo - 1] + (mo == 2 && leap ? 1 : 0);
}

}  // namespace doac
