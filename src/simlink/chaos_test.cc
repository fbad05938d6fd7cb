// The chaos injector on its own: its schedule and how it matches the
// supervisor's answers (the flight itself: eval/sitl_chaos_test.cc).
#include "simlink/chaos.h"

#include <gtest/gtest.h>

#include "sim/world.h"

namespace doac {
namespace {

ChaosConfig Only(ChaosFault f, uint64_t seed = 1) {
  ChaosConfig c;
  c.seed = seed;
  c.per_hour.fill(0);
  c.per_hour[static_cast<int>(f)] = 3600;  // one a second
  c.start_grace_s = 1;
  c.settle_s = 1;
  return c;
}

FailsafeEvent Action(double t, FailsafeAction a, FailsafeCondition c, bool may_command = true) {
  FailsafeEvent e;
  e.t = t;
  e.kind = FailsafeEvent::kAction;
  e.action = a;
  e.condition = c;
  e.may_command = may_command;
  return e;
}

// Ticks at 30 Hz until the injector starts a fault or `until_s`.
double TickUntilInjected(ChaosInjector* chaos, double from_s, double until_s) {
  for (double t = from_s; t < until_s; t += 1.0 / 30) {
    chaos->Tick(t);
    if (!chaos->injections().empty()) return t;
  }
  return -1;
}

TEST(Chaos, LostPositionIsTimedFromInjectionToTheMatchingHold) {
  sim::World world(sim::WorldConfig{}, 1);
  SimAutopilot ap(&world, "udp://:0", SimAutopilotConfig{});
  ChaosInjector chaos(Only(ChaosFault::kPositionLost));
  const auto drone = ChaosTargetOf(&ap);
  chaos.BeginSortie(drone.get(), 100, nullptr);  // the flight clock runs 100 s ahead of the world
  const double t = TickUntilInjected(&chaos, 0, 60);
  ASSERT_GE(t, 1.0);  // not within the start's grace
  const ChaosInjection& inj = chaos.injections().at(0);
  EXPECT_EQ(inj.fault, ChaosFault::kPositionLost);
  EXPECT_DOUBLE_EQ(inj.t_inject, 100 + t);
  // A hold for another cause is not the answer; the right one is.
  chaos.OnFailsafe(Action(t + 0.2, FailsafeAction::kHold, FailsafeCondition::kStalePerception));
  EXPECT_FALSE(chaos.injections()[0].answered());
  EXPECT_EQ(chaos.unprompted().size(), 1u);
  chaos.OnFailsafe(Action(t + 1.0, FailsafeAction::kHold, FailsafeCondition::kLostPosition));
  ASSERT_TRUE(chaos.injections()[0].answered());
  EXPECT_NEAR(chaos.injections()[0].time_to_action(), 1.0, 1e-9);
  EXPECT_TRUE(chaos.AllWithinBounds());
  const Json s = chaos.Summary();
  EXPECT_EQ(s["faults"]["position_lost"]["within_bound"], 1);
  EXPECT_EQ(s["faults"]["position_lost"]["max_ms"], 1000);
  EXPECT_EQ(s["faults"]["position_lost"]["bound_ms"], 1150);
}

TEST(Chaos, ALateAnswerBreaksTheBound) {
  sim::World world(sim::WorldConfig{}, 1);
  SimAutopilot ap(&world, "udp://:0", SimAutopilotConfig{});
  ChaosInjector chaos(Only(ChaosFault::kLinkLost, 2));
  const auto drone = ChaosTargetOf(&ap);
  chaos.BeginSortie(drone.get(), 0, nullptr);
  const double t = TickUntilInjected(&chaos, 0, 60);
  ASSERT_GE(t, 0);
  EXPECT_FALSE(chaos.AllWithinBounds());  // not answered at all yet
  chaos.OnFailsafe(Action(t + 2.0, FailsafeAction::kHold, FailsafeCondition::kLostHeartbeat));
  EXPECT_FALSE(chaos.AllWithinBounds());  // 2 s > 1.6 s
}

TEST(Chaos, NextFaultWaitsUntilTheSupervisorIsBackToContinue) {
  sim::World world(sim::WorldConfig{}, 1);
  SimAutopilot ap(&world, "udp://:0", SimAutopilotConfig{});
  ChaosConfig c = Only(ChaosFault::kVideoStall, 3);
  c.min_s[static_cast<int>(ChaosFault::kVideoStall)] = 1;
  c.max_s[static_cast<int>(ChaosFault::kVideoStall)] = 1;
  ChaosInjector chaos(c);
  const auto drone = ChaosTargetOf(&ap);
  chaos.BeginSortie(drone.get(), 0, nullptr);
  const double t = TickUntilInjected(&chaos, 0, 60);
  ASSERT_GE(t, 0);
  EXPECT_TRUE(chaos.video_stalled());
  chaos.OnFailsafe(Action(t + 0.5, FailsafeAction::kHold, FailsafeCondition::kStalePerception));
  double s = t;
  for (; s < t + 30; s += 1.0 / 30) chaos.Tick(s);  // still holding: nothing new
  EXPECT_FALSE(chaos.video_stalled());
  EXPECT_EQ(chaos.injections().size(), 1u);
  chaos.OnFailsafe(Action(s, FailsafeAction::kContinue, FailsafeCondition::kCount));
  for (; s < t + 90 && chaos.injections().size() < 2; s += 1.0 / 30) chaos.Tick(s);
  EXPECT_EQ(chaos.injections().size(), 2u);
}

// Over ARSDK the bounds are the Anafi's: its events come at once, so a
// takeover and a battery drop are answered within 0.5 s, and a lost link is
// the heartbeat's alone (its position does not age).
TEST(Chaos, TheAnafisBoundsAreItsOwn) {
  EXPECT_EQ(ChaosExpected(ChaosFault::kPilotTakeover, ChaosLink::kArsdk).bound_s, 0.5);
  EXPECT_EQ(ChaosExpected(ChaosFault::kPilotTakeover, ChaosLink::kMavlink).bound_s, 1.1);
  EXPECT_EQ(ChaosExpected(ChaosFault::kLinkLost, ChaosLink::kArsdk).causes,
            std::vector<std::string>{"lost_heartbeat"});
  EXPECT_EQ(ChaosExpected(ChaosFault::kVideoStall, ChaosLink::kArsdk).bound_s,
            ChaosExpected(ChaosFault::kVideoStall, ChaosLink::kMavlink).bound_s);

  sim::World world(sim::WorldConfig{}, 1);
  SimAnafiConfig dc;
  dc.bind_host = "127.0.0.1";
  dc.discovery_port = 0;
  dc.skycontroller = true;
  SimAnafi anafi(&world, dc);
  ChaosConfig c = Only(ChaosFault::kPilotTakeover, 4);
  c.link = ChaosLink::kArsdk;
  ChaosInjector chaos(c);
  const auto drone = ChaosTargetOf(&anafi);
  chaos.BeginSortie(drone.get(), 0, nullptr);
  const double t = TickUntilInjected(&chaos, 0, 60);
  ASSERT_GE(t, 0);
  // 0.6 s: within MAVLink's bound (1.1 s), not the Anafi's (0.5 s).
  chaos.OnFailsafe(Action(t + 0.6, FailsafeAction::kContinue, FailsafeCondition::kPilotTakeover,
                          /*may_command=*/false));
  ASSERT_TRUE(chaos.injections()[0].answered());
  EXPECT_FALSE(chaos.AllWithinBounds());
  const Json s = chaos.Summary();
  EXPECT_EQ(s["link"], "arsdk");
  EXPECT_EQ(s["faults"]["pilot_takeover"]["bound_ms"], 500);
}

}  // namespace
}  // namespace doac
