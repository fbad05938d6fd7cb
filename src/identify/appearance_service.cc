#include "identify/appearance_service.h"

#include <algorithm>
#include <chrono>
#include <set>
#include <string>

#include "identify/flank_group.h"

namespace doac {
namespace {

enum JobKind { kReference = 0, kQuery = 1, kReset = 2 };

// Left or right; kAny for views that show no flank.
FlankGroup SideGroup(Pose p) {
  const FlankGroup g = FlankGroupOf(p);
  return g == FlankGroup::kLeft || g == FlankGroup::kRight ? g : FlankGroup::kAny;
}

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

AppearanceService::AppearanceService(const AppearanceServiceConfig& cfg) : cfg_(cfg) {
  cfg_.matcher.min_inliers = cfg_.check.min_inliers;
  worker_ = std::thread([this] { Run(); });
}

AppearanceService::~AppearanceService() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

bool AppearanceService::WantsReference(int individual, Pose flank) const {
  const FlankGroup g = SideGroup(flank);
  if (g == FlankGroup::kAny || individual < 0) return false;
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = kept_.find({individual, static_cast<int>(g)});
  return it == kept_.end() || it->second < cfg_.check.max_references;
}

void AppearanceService::AddReference(int individual, Pose flank, const cv::Mat& crop) {
  if (crop.empty() || !WantsReference(individual, flank)) return;
  Job j;
  j.ref.individual = individual;
  j.ref.group = SideGroup(flank);
  j.ref.crop = crop.clone();
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++kept_[{individual, static_cast<int>(j.ref.group)}];
    ++stats_.references;
    j.seq = next_seq_++;
    j.epoch = epoch_;
    j.kind = kReference;
    jobs_.push_back(std::move(j));
  }
  cv_.notify_one();
}

bool AppearanceService::CanAsk() const {
  std::lock_guard<std::mutex> lock(mu_);
  return pending_ < cfg_.check.max_pending;
}

bool AppearanceService::Ask(const AppearanceQuery& q, const cv::Mat& crop, double now_s) {
  Job j;
  j.query = q;
  j.due_s = now_s + std::max(0.0, cfg_.sim_latency_s);
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (crop.empty() || pending_ >= cfg_.check.max_pending ||
        SideGroup(q.flank) == FlankGroup::kAny) {
      ++stats_.dropped;
      return false;
    }
    j.crop = crop.clone();
    j.seq = next_seq_++;
    j.epoch = epoch_;
    j.kind = kQuery;
    ++pending_;
    ++stats_.asked;
    open_.emplace_back(j.seq, j.due_s);
    jobs_.push_back(std::move(j));
  }
  cv_.notify_one();
  return true;
}

std::vector<AppearanceVerdict> AppearanceService::Poll(double now_s) {
  std::vector<AppearanceVerdict> out;
  std::unique_lock<std::mutex> lock(mu_);
  if (cfg_.sim_latency_s >= 0) {
    // Every question due by now is answered before the loop goes on.
    int64_t last_due = -1;
    for (const auto& [seq, due] : open_) {
      if (due <= now_s) last_due = seq;
    }
    done_cv_.wait(lock, [&] { return stop_ || last_due < 0 || answered_seq_ >= last_due; });
  }
  while (!done_.empty() && (cfg_.sim_latency_s < 0 || done_.front().due_s <= now_s)) {
    if (done_.front().has_verdict) out.push_back(done_.front().verdict);
    if (!open_.empty() && open_.front().first == done_.front().seq) open_.pop_front();
    done_.pop_front();
    --pending_;
  }
  return out;
}

void AppearanceService::Reset() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    jobs_.clear();
    done_.clear();
    open_.clear();
    kept_.clear();
    pending_ = 0;
    ++epoch_;
    Job j;
    j.kind = kReset;
    j.epoch = epoch_;
    j.seq = next_seq_++;
    jobs_.push_back(std::move(j));
  }
  cv_.notify_one();
}

AppearanceStats AppearanceService::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

void AppearanceService::Run() {
  while (true) {
    Job j;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
      if (stop_) return;
      j = std::move(jobs_.front());
      jobs_.pop_front();
    }
    const auto t0 = std::chrono::steady_clock::now();
    if (j.kind == kReset) {
      refs_.clear();
      continue;
    }
    if (j.kind == kReference) {
      try {
        j.ref.features = ExtractRootSift(j.ref.crop, cv::Rect(), cfg_.features, "appearance crop");
        j.ref.crop = cv::Mat();
        refs_.push_back(std::move(j.ref));
      } catch (const std::exception&) {
        // A crop with nothing to describe is no reference.
      }
      std::lock_guard<std::mutex> lock(mu_);
      stats_.worker_ms += MsSince(t0);
      continue;
    }
    const Done d = Answer(j);
    const double ms = MsSince(t0);
    {
      std::lock_guard<std::mutex> lock(mu_);
      stats_.worker_ms += ms;
      stats_.max_query_ms = std::max(stats_.max_query_ms, ms);
      if (j.epoch == epoch_) {
        ++stats_.answered;
        stats_.verdicts += d.has_verdict;
        answered_seq_ = std::max(answered_seq_, j.seq);
        done_.push_back(d);
      }
    }
    done_cv_.notify_all();
  }
}

AppearanceService::Done AppearanceService::Answer(const Job& j) {
  Done d;
  d.seq = j.seq;
  d.due_s = j.due_s;
  Features f;
  try {
    f = ExtractRootSift(j.crop, cv::Rect(), cfg_.features, "appearance question");
  } catch (const std::exception&) {
    return d;
  }
  const FlankGroup group = SideGroup(j.query.flank);
  const std::set<int> candidates(j.query.candidates.begin(), j.query.candidates.end());
  Gallery g(cfg_.gallery);
  int n = 0;
  for (const Reference& r : refs_) {
    if (r.group != group || !candidates.count(r.individual) || r.features.size() == 0) continue;
    g.Add({std::to_string(r.individual), "capture", group, r.features});
    ++n;
  }
  if (n == 0 || f.size() == 0) return d;
  g.Build();
  const std::vector<Match> m = Identify(g, f, group, cfg_.matcher, 1);
  if (m.empty() || !m[0].verified || m[0].inliers < cfg_.check.min_inliers ||
      m[0].score < cfg_.check.min_score) {
    return d;
  }
  d.has_verdict = true;
  d.verdict.individual = j.query.individual;
  d.verdict.same_as = std::stoi(m[0].individual);
  d.verdict.flank = j.query.flank;
  d.verdict.score = m[0].score;
  d.verdict.inliers = m[0].inliers;
  return d;
}

}  // namespace doac
