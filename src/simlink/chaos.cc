#include "simlink/chaos.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vehicle/vehicle.h"  // MonotonicSeconds

namespace doac {
namespace {

constexpr int kN = static_cast<int>(ChaosFault::kCount);

bool Instant(ChaosFault f) {
  return f == ChaosFault::kBatteryLow || f == ChaosFault::kBatteryCritical;
}

}  // namespace

const char* ChaosFaultName(ChaosFault f) {
  switch (f) {
    case ChaosFault::kLinkLost:
      return "link_lost";
    case ChaosFault::kPositionLost:
      return "position_lost";
    case ChaosFault::kVideoStall:
      return "video_stall";
    case ChaosFault::kCorruptFrames:
      return "corrupt_frames";
    case ChaosFault::kDiskFull:
      return "disk_full";
    case ChaosFault::kPilotTakeover:
      return "pilot_takeover";
    case ChaosFault::kBatteryLow:
      return "battery_low";
    case ChaosFault::kBatteryCritical:
      return "battery_critical";
    case ChaosFault::kCount:
      break;
  }
  return "none";
}

const char* ChaosLinkName(ChaosLink link) {
  return link == ChaosLink::kArsdk ? "arsdk" : "mavlink";
}

ChaosExpectation ChaosExpected(ChaosFault f, ChaosLink link) {
  if (link == ChaosLink::kArsdk) {
    // docs/flight.md "Fault table (Anafi)": AnafiVehicle's answers.
    switch (f) {
      case ChaosFault::kLinkLost:  // any datagram is a heartbeat; the position does not age
        return {"hold", {"lost_heartbeat"}, 1.6};
      case ChaosFault::kPositionLost:  // the next 1 Hz PositionChanged says no fix
        return {"hold", {"lost_position"}, 1.15};
      case ChaosFault::kPilotTakeover:  // pilotingSource, an event sent at once
        return {"yield", {"pilot_takeover"}, 0.5};
      case ChaosFault::kBatteryLow:  // BatteryStateChanged, an event sent on change
        return {"return", {"battery_low"}, 0.5};
      case ChaosFault::kBatteryCritical:
        return {"land", {"battery_critical"}, 0.5};
      default:  // video and disk: the same mission loop as over MAVLink
        break;
    }
  }
  switch (f) {
    case ChaosFault::kLinkLost:  // radio dead: whichever times out first
      return {"hold", {"lost_heartbeat", "lost_position"}, 1.6};
    case ChaosFault::kPositionLost:
      return {"hold", {"lost_position"}, 1.15};
    case ChaosFault::kVideoStall:  // no frames: perception goes stale first
      return {"hold", {"stale_perception", "video_stall"}, 0.6};
    case ChaosFault::kCorruptFrames:  // as the video read error
      return {"hold", {"video_error"}, 0.15};
    case ChaosFault::kDiskFull:
      // No row in the table; this code's bound. The writer is not in
      // lockstep (it runs on the wall clock while the world runs ~30 times
      // faster), so this one is timed on the wall clock: the failing write
      // (or the one under way as the disk filled) to the hold.
      return {"hold", {"sink_error"}, 0.5};
    case ChaosFault::kPilotTakeover:  // the 1 Hz heartbeat shows it
      return {"yield", {"pilot_takeover"}, 1.1};
    case ChaosFault::kBatteryLow:  // SYS_STATUS at 2 Hz
      return {"return", {"battery_low"}, 0.7};
    case ChaosFault::kBatteryCritical:
      return {"land", {"battery_critical"}, 0.7};
    case ChaosFault::kCount:
      break;
  }
  return {};
}

ChaosInjector::ChaosInjector(const ChaosConfig& cfg) : cfg_(cfg), rng_(cfg.seed ^ 0xc4a05ull) {}

void ChaosInjector::BeginSortie(ChaosTarget* drone, double flight_t0,
                                std::function<void(bool)> set_disk_full) {
  drone_ = drone;
  set_disk_full_ = std::move(set_disk_full);
  ++sortie_;
  flight_t0_ = flight_t0;
  world_t_ = 0;
  active_ = ChaosFault::kCount;
  supervisor_continue_ = true;
  may_command_ = true;
  stop_pending_ = false;
  writer_front_t_ = -1e9;
  reengage_ = false;
  stop_ = false;
  current_ = -1;
  settled_since_ = flight_t0 + cfg_.start_grace_s - cfg_.settle_s;
  next_fault_t_ = -1;
}

void ChaosInjector::ScheduleNext() {
  double total = 0;
  for (double r : cfg_.per_hour) total += std::max(0.0, r);
  if (total <= 0) {
    next_fault_t_ = 1e18;
    return;
  }
  std::exponential_distribution<double> gap(total / 3600.0);
  std::discrete_distribution<int> kind(cfg_.per_hour.begin(), cfg_.per_hour.end());
  next_fault_t_ = Now() + gap(rng_);
  next_ = static_cast<ChaosFault>(kind(rng_));
}

void ChaosInjector::Start(ChaosFault f) {
  const int i = static_cast<int>(f);
  ChaosInjection inj;
  inj.fault = f;
  inj.sortie = sortie_;
  inj.t_inject = Now();
  inj.wall_inject = MonotonicSeconds();
  inj.t_trigger = f == ChaosFault::kDiskFull ? -1 : inj.t_inject;
  inj.exercised = f != ChaosFault::kDiskFull;
  std::uniform_real_distribution<double> dur(cfg_.min_s[i], std::max(cfg_.min_s[i], cfg_.max_s[i]));
  inj.duration_s = Instant(f) ? 0 : dur(rng_);
  injections_.push_back(inj);
  current_ = static_cast<int>(injections_.size()) - 1;
  clear_at_ = inj.t_inject + inj.duration_s;
  next_fault_t_ = -1;
  settled_since_ = inj.t_inject;  // the next waits until this one is over and answered
  switch (f) {
    case ChaosFault::kLinkLost:
      drone_->SetTransmitting(false);
      break;
    case ChaosFault::kPositionLost:
      drone_->SetPositionValid(false);
      break;
    case ChaosFault::kDiskFull:
      if (set_disk_full_) set_disk_full_(true);
      // A capture still to be written fails now or when its turn comes.
      if (writer_front_t_ > -1e8) injections_[current_].exercised = true;
      break;
    case ChaosFault::kPilotTakeover:
      drone_->PilotTakeover();
      break;
    case ChaosFault::kBatteryLow:
      drone_->SetBattery(0.15);
      break;
    case ChaosFault::kBatteryCritical:
      drone_->SetBattery(0.05);
      break;
    default:  // video faults: the frame source asks
      break;
  }
  active_ = Instant(f) ? ChaosFault::kCount : f;
}

void ChaosInjector::Clear() {
  if (active_ == ChaosFault::kCount) return;
  ChaosInjection& inj = injections_[current_];
  inj.t_clear = Now();
  switch (active_) {
    case ChaosFault::kLinkLost:
      if (drone_) drone_->SetTransmitting(true);
      break;
    case ChaosFault::kPositionLost:
      if (drone_) drone_->SetPositionValid(true);
      break;
    case ChaosFault::kDiskFull:
      if (set_disk_full_) set_disk_full_(false);
      break;
    default:
      break;
  }
  active_ = ChaosFault::kCount;
  settled_since_ = Now();
}

void ChaosInjector::Tick(double world_t) {
  world_t_ = world_t;
  const double now = Now();
  // A latched hold (sink_error): the sortie is over once the disk is back.
  if (stop_pending_ && active_ != ChaosFault::kDiskFull) stop_ = true;
  if (active_ == ChaosFault::kPilotTakeover) {
    ChaosInjection& inj = injections_[current_];
    if (inj.t_reengage < 0 && now >= clear_at_) {
      inj.t_reengage = now;
      reengage_ = true;  // the operator's re-engage (SIGUSR2 in flight)
    } else if (inj.t_reengage >= 0 && drone_ && drone_->InControl() && may_command_) {
      inj.t_back_in_control = now;
      Clear();
    } else if (inj.t_reengage >= 0 && now - inj.t_reengage > cfg_.answer_window_s) {
      Clear();  // never back: the summary shows it
    }
    return;
  }
  if (active_ != ChaosFault::kCount) {
    if (now >= clear_at_) Clear();
    return;
  }
  if (next_fault_t_ < 0) {
    // After a fault: wait for its answer, then until the supervisor lets
    // the mission fly again.
    bool calm = supervisor_continue_ && may_command_;
    if (current_ >= 0) {
      const ChaosInjection& inj = injections_[current_];
      if (inj.exercised && !inj.answered() && now - inj.t_trigger <= cfg_.answer_window_s) {
        calm = false;
      }
    }
    if (!calm) {
      settled_since_ = now;
    } else if (now - settled_since_ >= cfg_.settle_s) {
      ScheduleNext();
    }
    return;
  }
  if (now >= next_fault_t_ && drone_) Start(next_);
}

void ChaosInjector::EndSortie() {
  drone_ = nullptr;  // gone with its mission: nothing to undo on it
  Clear();
  if (current_ >= 0) {
    ChaosInjection& inj = injections_[current_];
    // The flight ended before the fault could be answered (the last
    // seconds of the hour): not exercised.
    if (!inj.answered() && inj.exercised &&
        Now() - inj.t_trigger < ChaosExpected(inj.fault, cfg_.link).bound_s) {
      inj.exercised = false;
    }
  }
  set_disk_full_ = nullptr;
  stop_pending_ = false;
  stop_ = false;  // the next sortie's loop reads it before its first step
  reengage_ = false;
}

void ChaosInjector::OnCapture(double world_t) {
  if (active_ != ChaosFault::kDiskFull || current_ < 0) return;
  // A write queued in the last second may land after the disk is back.
  if (clear_at_ - (flight_t0_ + world_t) >= 1.0) injections_[current_].exercised = true;
}

void ChaosInjector::OnWriterFront(double world_t, double wall_s) {
  writer_front_t_ = world_t < 0 ? -1e9 : flight_t0_ + world_t;
  writer_front_wall_ = wall_s;
}

void ChaosInjector::OnFailsafe(const FailsafeEvent& e) {
  if (e.kind != FailsafeEvent::kAction) return;
  const double t = flight_t0_ + e.t;
  supervisor_continue_ = e.action == FailsafeAction::kContinue;
  may_command_ = e.may_command;
  const std::string action = e.may_command ? FailsafeActionName(e.action) : "yield";
  const std::string cause = FailsafeConditionName(e.condition);
  if (action == "continue") return;
  if (e.condition == FailsafeCondition::kSinkError) stop_pending_ = true;
  if (current_ >= 0) {
    ChaosInjection& inj = injections_[current_];
    const ChaosExpectation x = ChaosExpected(inj.fault, cfg_.link);
    const bool expected =
        action == x.action && std::find(x.causes.begin(), x.causes.end(), cause) != x.causes.end();
    if (!inj.answered() && expected && inj.fault == ChaosFault::kDiskFull && inj.t_trigger < 0) {
      // The failing write began when the disk went full (a write under
      // way) or when the writer took up the capture it failed on.
      inj.t_trigger = std::max(inj.t_inject, writer_front_t_);
      inj.wall_trigger = std::max(inj.wall_inject, writer_front_wall_);
      inj.exercised = true;
    }
    if (!inj.answered() && inj.t_trigger >= 0 && t >= inj.t_trigger && expected) {
      inj.t_action = t;
      inj.wall_action = MonotonicSeconds();
      inj.action = action;
      inj.cause = cause;
      return;
    }
    if (expected) return;  // the same answer again (e.g. hold after a re-engage)
  }
  char b[200];
  std::snprintf(b, sizeof b, "%.3f %s cause=%s during=%s", t, action.c_str(), cause.c_str(),
                active_ == ChaosFault::kCount ? "none" : ChaosFaultName(active_));
  unprompted_.push_back(b);
}

bool ChaosInjector::AllWithinBounds() const {
  for (const ChaosInjection& inj : injections_) {
    if (!inj.exercised) continue;
    if (!inj.answered() || inj.time_to_action() > ChaosExpected(inj.fault, cfg_.link).bound_s)
      return false;
    if (inj.fault == ChaosFault::kPilotTakeover && inj.t_reengage >= 0 &&
        inj.t_back_in_control < 0) {
      return false;
    }
  }
  return true;
}

Json ChaosInjector::Summary() const {
  Json faults = Json::object();
  for (int i = 0; i < kN; ++i) {
    const auto f = static_cast<ChaosFault>(i);
    const ChaosExpectation x = ChaosExpected(f, cfg_.link);
    int injected = 0, exercised = 0, answered = 0, within = 0;
    double max_s = -1, sum_s = 0;
    for (const ChaosInjection& inj : injections_) {
      if (inj.fault != f) continue;
      ++injected;
      if (!inj.exercised) continue;
      ++exercised;
      if (!inj.answered()) continue;
      ++answered;
      const double tt = inj.time_to_action();
      if (tt <= x.bound_s) ++within;
      max_s = std::max(max_s, tt);
      sum_s += tt;
    }
    faults[ChaosFaultName(f)] = {{"injected", injected},
                                 {"exercised", exercised},
                                 {"answered", answered},
                                 {"within_bound", within},
                                 {"action", x.action},
                                 {"causes", x.causes},
                                 {"bound_ms", std::round(1000 * x.bound_s)},
                                 {"clock", f == ChaosFault::kDiskFull ? "monotonic" : "flight"},
                                 {"max_ms", answered ? std::round(1000 * max_s) : -1},
                                 {"mean_ms", answered ? std::round(1000 * sum_s / answered) : -1}};
  }
  int reengaged = 0, back = 0;
  double max_back_s = -1;
  Json list = Json::array();
  for (const ChaosInjection& inj : injections_) {
    if (inj.t_reengage >= 0) {
      ++reengaged;
      if (inj.t_back_in_control >= 0) {
        ++back;
        max_back_s = std::max(max_back_s, inj.t_back_in_control - inj.t_reengage);
      }
    }
    Json j = {{"fault", ChaosFaultName(inj.fault)},
              {"sortie", inj.sortie},
              {"t_inject_s", inj.t_inject},
              {"duration_s", inj.duration_s},
              {"exercised", inj.exercised},
              {"action", inj.action},
              {"cause", inj.cause}};
    if (inj.t_trigger >= 0) j["t_trigger_s"] = inj.t_trigger;
    if (inj.answered()) {
      j["time_to_action_ms"] = std::round(1000 * inj.time_to_action());
      j["within_bound"] = inj.time_to_action() <= ChaosExpected(inj.fault, cfg_.link).bound_s;
    }
    if (inj.t_reengage >= 0) {
      j["reengage_to_control_ms"] =
          inj.t_back_in_control >= 0 ? std::round(1000 * (inj.t_back_in_control - inj.t_reengage))
                                     : -1;
    }
    list.push_back(j);
  }
  return {{"seed", cfg_.seed},
          {"link", ChaosLinkName(cfg_.link)},
          {"faults", faults},
          {"reengage",
           {{"requested", reengaged},
            {"back_in_control", back},
            {"max_ms", back ? std::round(1000 * max_back_s) : -1}}},
          {"unprompted_actions", unprompted_},
          {"all_within_bounds", AllWithinBounds()},
          {"injections", list}};
}

}  // namespace doac
