// The appearance check, mission side: which crops are asked about, and how
// the roster merges two entries a verdict says are one animal.
#include "mission/appearance.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "mission/flank_goals.h"
#include "mission/herd_roster.h"
#include "mission/test_util.h"
#include "mission/tracked_scene.h"

namespace doac {
namespace {

using testing::BoxAt;
using testing::Det;
using testing::Frame;

// No telemetry: the roster cannot re-associate by position, so an animal
// hidden long enough to lose its track comes back as a new entry.
struct Herd {
  Json cfg = Json::object();
  TrackedScene scene{cfg};
  HerdRoster roster{RosterConfig{}, CameraFromConfig(cfg), PositionErrors{}};
  int64_t idx = 1;
  double t = 0;
  void Step(std::vector<Detection> dets) {
    const FrameInput f = Frame(idx++, std::move(dets));
    t = f.t;
    scene.Update(f, Command());
    roster.Update(scene, f.t);
  }
};

AppearanceConfig On() {
  AppearanceConfig c;
  c.enabled = true;
  return c;
}

const Detection kLeftZebra = Det(BoxAt(1920, 1200, 400, 250), Pose::kLeft);

TEST(HerdRoster, MergeHandsTracksFlanksAndPositionToTheEarlierEntry) {
  Herd h;
  for (int i = 0; i < 20; ++i) h.Step({kLeftZebra});
  h.roster.Captured(1, Pose::kLeft, 0.8, h.t);
  for (int i = 0; i < 60; ++i) h.Step({});
  for (int i = 0; i < 20; ++i) h.Step({Det(BoxAt(1920, 1200, 400, 250), Pose::kRight)});
  ASSERT_EQ(h.roster.entries().size(), 2u);
  h.roster.Captured(2, Pose::kRight, 0.7, h.t);
  const int new_track = h.roster.entries()[1].track_id;
  ASSERT_GE(new_track, 0);
  EXPECT_EQ(h.roster.individuals(), 2);

  ASSERT_TRUE(h.roster.Merge(2, 1));
  const RosterEntry& r = *h.roster.Find(1);
  EXPECT_EQ(r.track_id, new_track);
  EXPECT_EQ(h.roster.IdOf(new_track), 1);
  EXPECT_TRUE(r.HasFlank(Pose::kLeft));
  EXPECT_TRUE(r.HasFlank(Pose::kRight));
  EXPECT_EQ(r.track_ids.size(), 2u);
  const RosterEntry& gone = *h.roster.Find(2);
  EXPECT_EQ(gone.merged_into, 1);
  EXPECT_EQ(gone.state, RosterState::kDone);
  EXPECT_EQ(gone.track_id, -1);
  EXPECT_EQ(h.roster.Resolve(2), 1);
  EXPECT_EQ(h.roster.individuals(), 1);
  EXPECT_EQ(h.roster.ToJson()["individuals"][1]["merged_into"], 1);
  // The merged track keeps feeding the earlier entry; no third one appears.
  for (int i = 0; i < 5; ++i) h.Step({Det(BoxAt(1920, 1200, 400, 250), Pose::kRight)});
  EXPECT_EQ(h.roster.entries().size(), 2u);
  EXPECT_EQ(h.roster.Find(1)->track_id, new_track);
  EXPECT_FALSE(h.roster.Merge(2, 1));  // one entry already
}

TEST(HerdRoster, TwoAnimalsInOneFrameAreNeverMerged) {
  Herd h;
  for (int i = 0; i < 20; ++i) {
    h.Step({kLeftZebra, Det(BoxAt(600, 1200, 400, 250), Pose::kLeft)});
  }
  ASSERT_EQ(h.roster.entries().size(), 2u);
  EXPECT_FALSE(h.roster.Merge(2, 1));
  EXPECT_EQ(h.roster.individuals(), 2);
  // Nor animals of two classes.
  Herd g;
  for (int i = 0; i < 20; ++i) g.Step({kLeftZebra});
  for (int i = 0; i < 60; ++i) g.Step({});
  for (int i = 0; i < 20; ++i) g.Step({Det(BoxAt(1920, 1200, 400, 250), Pose::kLeft, 0.9f, 1)});
  ASSERT_EQ(g.roster.entries().size(), 2u);
  EXPECT_FALSE(g.roster.Merge(2, 1));
}

TEST(FlankGoals, MergeKeepsTheCollectedFlanksOfBoth) {
  FlankBurstConfig c;
  c.frames_per_flank = 1;
  FlankGoals g(c);
  g.Captured(1, Pose::kLeft, 0);
  g.Captured(2, Pose::kRight, 1);
  SpeciesProfile s;
  s.flanks = {Pose::kLeft, Pose::kRight};
  EXPECT_FALSE(g.Complete(1, s));
  g.Merge(2, 1);
  EXPECT_TRUE(g.Complete(1, s));
  EXPECT_TRUE(g.Collected(2).empty());
}

TEST(AppearanceAsker, AsksAboutANewEntryShowingAFlankAnEarlierOneHasBeenPhotographedOn) {
  Herd h;
  for (int i = 0; i < 20; ++i) h.Step({kLeftZebra});
  for (int i = 0; i < 60; ++i) h.Step({});
  AppearanceAsker asker(On());
  std::vector<AppearanceQuery> q;
  // Entry 1 has no capture yet: nothing to compare with.
  for (int i = 0; i < 20; ++i) {
    h.Step({kLeftZebra});
    asker.Ask(h.roster, h.scene, h.t, &q);
  }
  ASSERT_EQ(h.roster.entries().size(), 2u);
  EXPECT_TRUE(q.empty());
  h.roster.Captured(1, Pose::kLeft, 0.8, h.t);
  h.Step({kLeftZebra});
  asker.Ask(h.roster, h.scene, h.t, &q);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].individual, 2);
  EXPECT_EQ(q[0].flank, Pose::kLeft);
  EXPECT_EQ(q[0].candidates, std::vector<int>{1});
  EXPECT_EQ(q[0].frame_idx, h.idx - 1);
  EXPECT_EQ(q[0].track_id, h.roster.Find(2)->track_id);
  // Not again within interval_s.
  h.Step({kLeftZebra});
  asker.Ask(h.roster, h.scene, h.t, &q);
  EXPECT_EQ(q.size(), 1u);
}

TEST(AppearanceAsker, NeverComparesAcrossFlanksOrWithAnAnimalInSight) {
  Herd h;
  for (int i = 0; i < 20; ++i) h.Step({kLeftZebra});
  h.roster.Captured(1, Pose::kLeft, 0.8, h.t);
  for (int i = 0; i < 60; ++i) h.Step({});
  AppearanceAsker asker(On());
  std::vector<AppearanceQuery> q;
  // The new entry shows its right flank: entry 1 has only a left one.
  for (int i = 0; i < 20; ++i) {
    h.Step({Det(BoxAt(1920, 1200, 400, 250), Pose::kRight)});
    asker.Ask(h.roster, h.scene, h.t, &q);
  }
  EXPECT_TRUE(q.empty());
  // Two animals in sight together are two animals: no question.
  Herd g;
  for (int i = 0; i < 20; ++i) g.Step({kLeftZebra});
  g.roster.Captured(1, Pose::kLeft, 0.8, g.t);
  for (int i = 0; i < 20; ++i) {
    g.Step({kLeftZebra, Det(BoxAt(600, 1200, 400, 250), Pose::kLeft)});
    asker.Ask(g.roster, g.scene, g.t, &q);
  }
  EXPECT_TRUE(q.empty());
}

TEST(AppearanceAsker, SmallBoxesAndADisabledCheckAskNothingAndQuestionsAreBounded) {
  for (int variant = 0; variant < 3; ++variant) {
    Herd h;
    const Detection z = variant == 1 ? Det(BoxAt(1920, 1200, 200, 120), Pose::kLeft) : kLeftZebra;
    for (int i = 0; i < 20; ++i) h.Step({z});
    h.roster.Captured(1, Pose::kLeft, 0.8, h.t);
    for (int i = 0; i < 60; ++i) h.Step({});
    AppearanceConfig c = On();
    c.enabled = variant != 2;
    c.interval_s = 0;
    c.max_queries = 3;
    AppearanceAsker asker(c);
    std::vector<AppearanceQuery> q;
    for (int i = 0; i < 30; ++i) {
      h.Step({z});
      asker.Ask(h.roster, h.scene, h.t, &q);
    }
    EXPECT_EQ(q.size(), variant == 0 ? 3u : 0u) << "variant " << variant;
  }
}

TEST(AppearanceAsker, ACaptureOfANewEntryIsAQuestionToo) {
  Herd h;
  for (int i = 0; i < 20; ++i) h.Step({kLeftZebra});
  h.roster.Captured(1, Pose::kLeft, 0.8, h.t);
  for (int i = 0; i < 60; ++i) h.Step({});
  for (int i = 0; i < 5; ++i) h.Step({kLeftZebra});
  ASSERT_EQ(h.roster.entries().size(), 2u);
  AppearanceConfig c = On();
  c.from_tracks = false;
  c.from_captures = true;  // off by default
  AppearanceAsker asker(c);
  std::vector<AppearanceQuery> q;
  asker.Ask(h.roster, h.scene, h.t, &q);  // tracked views: not asked about
  EXPECT_TRUE(q.empty());
  const Box b = BoxAt(1920, 1200, 380, 240);
  asker.AskCaptured(h.roster, 2, Pose::kBackLeft, b, h.idx - 1, h.t, &q);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].individual, 2);
  EXPECT_EQ(q[0].flank, Pose::kLeft);
  EXPECT_EQ(q[0].candidates, std::vector<int>{1});
  EXPECT_EQ(q[0].box.x1, b.x1);
  // A right-flank capture: entry 1 has no right flank to compare with.
  asker.AskCaptured(h.roster, 2, Pose::kRight, b, h.idx - 1, h.t, &q);
  EXPECT_EQ(q.size(), 1u);
}

TEST(AppearanceConfig, RefusesBadValuesNamingTheKey) {
  Json cfg = {{"mission", {{"appearance", {{"min_score", 2}}}}}};
  try {
    AppearanceConfigFromConfig(cfg);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mission.appearance.min_score"), std::string::npos);
  }
  EXPECT_FALSE(AppearanceConfigFromConfig(Json::object()).enabled);  // off unless asked
  EXPECT_TRUE(
      AppearanceConfigFromConfig({{"mission", {{"appearance", {{"enabled", true}}}}}}).enabled);
}

}  // namespace
}  // namespace doac
