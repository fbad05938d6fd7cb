// Short chaos flights over loopback MAVLink and ARSDK: faults at a high
// rate, every one answered within its bound, every record whole, the summary
// written.
#include "eval/sitl_chaos.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>

#include "core/atomic_file.h"
#include "eval/sim_mission.h"
#include "sim/scenario.h"

namespace doac {
namespace {

std::string Scratch(const std::string& name) {
  const std::string dir =
      ::testing::TempDir() + "/doac_chaos_" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  MakeDirs(dir);
  return dir;
}

// Every fault about every 8 s of flight, short ones, so two minutes see each kind.
ChaosConfig Busy(uint64_t seed) {
  ChaosConfig c;
  c.seed = seed;
  c.per_hour = {450, 450, 450, 450, 450, 450, 120, 120};
  c.min_s = {1.5, 1.5, 1.0, 0.3, 6, 1.5, 0, 0};
  c.max_s = {3, 3, 2, 1, 10, 3, 0, 0};
  c.start_grace_s = 2;
  c.settle_s = 1;
  return c;
}

// A flight of `flight_s` over the herd with `chaos`, files into `dir`.
ChaosFlightResult Fly(const std::string& dir, double flight_s, const ChaosConfig& chaos,
                      const std::string& policy = "orbit") {
  ChaosFlightOptions o;
  o.flight_s = flight_s;
  o.chaos = chaos;
  o.out_dir = dir;
  o.rss_every_s = 10;
  o.log = [](const std::string&) {};
  const Json cfg =
      SimMissionConfig(Json::object(), sim::LoadScenario("herd"), {"sim.restart_when_done=true"});
  return RunSitlChaosFlight(cfg, policy, 1, o);
}

TEST(SitlChaos, EveryFaultIsAnsweredWithinItsBoundAndNoRecordBreaks) {
  const std::string dir = Scratch("busy");
  const ChaosFlightResult r = Fly(dir, 120, Busy(3));
  const Json& s = r.summary;
  std::printf("%s", ChaosTable(s).c_str());

  // The summary on disk is the one returned.
  ASSERT_TRUE(std::filesystem::exists(dir + "/chaos.json"));
  EXPECT_EQ(Json::parse(ReadFile(dir + "/chaos.json")), s);

  std::set<std::string> kinds;
  int exercised = 0;
  for (const Json& inj : s["injections"]) {
    if (!inj["exercised"].get<bool>()) continue;
    ++exercised;
    kinds.insert(inj["fault"].get<std::string>());
    EXPECT_TRUE(inj.contains("time_to_action_ms")) << inj.dump();
    EXPECT_TRUE(inj.value("within_bound", false)) << inj.dump();
  }
  EXPECT_GE(exercised, 8) << s.dump(1);
  EXPECT_GE(kinds.size(), 5u) << s.dump(1);
  EXPECT_TRUE(s["all_within_bounds"].get<bool>()) << s.dump(1);
  EXPECT_TRUE(s["unprompted_actions"].empty()) << s["unprompted_actions"].dump();
  // A re-engage after each takeover put the autopilot back in OFFBOARD.
  EXPECT_EQ(s["reengage"]["back_in_control"], s["reengage"]["requested"]);

  const Json& rec = s["records"];
  EXPECT_TRUE(rec["ok"].get<bool>()) << rec.dump();
  EXPECT_EQ(rec["capture_json_torn"], 0);
  EXPECT_EQ(rec["capture_missing"], 0);
  EXPECT_EQ(rec["events_bad_rows"], 0);
  EXPECT_GT(rec["events_rows"].get<int64_t>(), 1000);
  EXPECT_NEAR(s["flight_s"].get<double>(), 120, 1.5);
  EXPECT_GE(s["rss"]["samples_s_kib"].size(), 10u);
  EXPECT_TRUE(r.ok);
  std::filesystem::remove_all(dir);
}

TEST(SitlChaos, AFullDiskHoldsEndsTheSortieAndTearsNoRecord) {
  const std::string dir = Scratch("disk");
  ChaosFlightOptions o;
  o.flight_s = 180;
  o.chaos.seed = 5;
  o.chaos.per_hour.fill(0);
  o.chaos.per_hour[static_cast<int>(ChaosFault::kDiskFull)] = 300;
  o.chaos.min_s[static_cast<int>(ChaosFault::kDiskFull)] = 20;
  o.chaos.max_s[static_cast<int>(ChaosFault::kDiskFull)] = 30;
  o.out_dir = dir;
  o.log = [](const std::string&) {};
  const Json cfg =
      SimMissionConfig(Json::object(), sim::LoadScenario("herd"), {"sim.restart_when_done=true"});
  // The paper's policy, restarted after each capture, captures often.
  const ChaosFlightResult r = RunSitlChaosFlight(cfg, "paper", 1, o);
  const Json& s = r.summary;
  std::printf("%s", ChaosTable(s).c_str());
  const Json& disk = s["faults"]["disk_full"];
  EXPECT_GE(disk["exercised"].get<int>(), 1) << s.dump(1);
  EXPECT_EQ(disk["within_bound"], disk["exercised"]) << s.dump(1);
  // sink_error is latched: the sortie ended and the next one flew on.
  EXPECT_GE(s["sorties"].size(), 2u) << s["sorties"].dump() << s["injections"].dump();
  EXPECT_NE(s["sorties"][0]["failsafe"].get<std::string>().find("sink_error"), std::string::npos);
  const Json& rec = s["records"];
  EXPECT_EQ(rec["capture_json_torn"], 0) << rec.dump();
  EXPECT_EQ(rec["capture_missing"], 0) << rec.dump();
  EXPECT_EQ(rec["events_bad_rows"], 0) << rec.dump();
  EXPECT_EQ(rec["events_rows"], rec["events_expected"]) << rec.dump();
  // The capture folder is back where it was, with every finished record.
  EXPECT_FALSE(std::filesystem::is_regular_file(dir + "/sortie_01/captures"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/sortie_01/captures.away"));
  EXPECT_TRUE(r.ok);
  std::filesystem::remove_all(dir);
}

// The Anafi over ARSDK, behind a SkyController: the same schedule and
// checks, the Anafi's own means (no transmission, PositionChanged without a
// fix, the SkyController's pilot taking the sticks) and its bounds. A fault
// doac's AnafiVehicle did not answer (or answered late) fails the test.
TEST(ArsdkChaos, EveryFaultIsAnsweredWithinTheAnafisBound) {
  const std::string dir = Scratch("arsdk");
  ChaosConfig chaos = Busy(7);
  chaos.link = ChaosLink::kArsdk;
  const ChaosFlightResult r = Fly(dir, 150, chaos);
  const Json& s = r.summary;
  std::printf("%s", ChaosTable(s).c_str());
  EXPECT_EQ(s["link"], "arsdk");
  EXPECT_EQ(Json::parse(ReadFile(dir + "/chaos.json")), s);
  ASSERT_TRUE(std::filesystem::exists(dir + "/sortie_01/arsdk_link.json"));

  std::map<std::string, int> answered;
  for (const Json& inj : s["injections"]) {
    if (!inj["exercised"].get<bool>()) continue;
    EXPECT_TRUE(inj.contains("time_to_action_ms")) << "unanswered: " << inj.dump();
    EXPECT_TRUE(inj.value("within_bound", false)) << inj.dump();
    if (inj.value("within_bound", false)) ++answered[inj["fault"].get<std::string>()];
  }
  // The faults the Anafi answers in its own way each bit and were answered.
  for (const char* f : {"link_lost", "position_lost", "pilot_takeover", "video_stall"}) {
    EXPECT_GE(answered[f], 1) << f << "\n" << s.dump(1);
  }
  EXPECT_GE(answered["battery_low"] + answered["battery_critical"], 1) << s.dump(1);
  EXPECT_EQ(s["faults"]["pilot_takeover"]["bound_ms"], 500);
  EXPECT_TRUE(s["all_within_bounds"].get<bool>()) << s.dump(1);
  EXPECT_TRUE(s["unprompted_actions"].empty()) << s["unprompted_actions"].dump();
  // Each re-engage got the piloting source back from the SkyController.
  EXPECT_GE(s["reengage"]["requested"].get<int>(), 1);
  EXPECT_EQ(s["reengage"]["back_in_control"], s["reengage"]["requested"]);
  const Json& rec = s["records"];
  EXPECT_TRUE(rec["ok"].get<bool>()) << rec.dump();
  EXPECT_GT(rec["events_rows"].get<int64_t>(), 1000);
  EXPECT_NEAR(s["flight_s"].get<double>(), 150, 1.5);
  EXPECT_TRUE(r.ok);
  std::filesystem::remove_all(dir);
}

TEST(SitlChaos, NoRatesNoFaults) {
  ChaosConfig none;
  none.per_hour.fill(0);
  ChaosInjector idle(none);
  idle.BeginSortie(nullptr, 0, nullptr);
  for (int i = 0; i < 3000; ++i) idle.Tick(i * 0.1);
  EXPECT_TRUE(idle.injections().empty());
  EXPECT_TRUE(idle.AllWithinBounds());
}

}  // namespace
}  // namespace doac
