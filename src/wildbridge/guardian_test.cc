#include "wildbridge/guardian.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>

#include "wildbridge/test_server.h"

namespace doac::wildbridge {
namespace {

TEST(RunGuardian, EofSendsZeroSticksThenTheSafeAction) {
  testing::TestServer app([](const AppRequest& q) { return AppReply("Received: " + q.uri); });
  GuardianConfig cfg;
  cfg.client.host = "127.0.0.1";
  cfg.client.http_port = app.port();
  cfg.client.safety_token = "98";
  cfg.action = SafeAction::kReturn;
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  ASSERT_EQ(::write(p[1], "hello\n", 6), 6);
  ::close(p[1]);  // doac "dies"
  const GuardianReport rep = RunGuardian(cfg, p[0]);
  ::close(p[0]);
  EXPECT_TRUE(rep.acted);
  EXPECT_GE(rep.zero_sent_s, rep.eof_s);
  EXPECT_LT(rep.zero_sent_s - rep.eof_s, 0.5);
  const auto reqs = app.requests();
  ASSERT_EQ(reqs.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(reqs[i].uri, "/send/stick");
    EXPECT_EQ(reqs[i].body, "0.0000,0.0000,0.0000,0.0000");
    EXPECT_EQ(reqs[i].token, "98");
  }
  EXPECT_EQ(reqs[3].uri, "/send/RTH");
}

TEST(RunGuardian, ByeMeansACleanEndOnlyZeroSticksAreSent) {
  testing::TestServer app([](const AppRequest&) { return AppReply("x"); });
  GuardianConfig cfg;
  cfg.client.host = "127.0.0.1";
  cfg.client.http_port = app.port();
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  ASSERT_EQ(::write(p[1], "bye\n", 4), 4);
  ::close(p[1]);
  const GuardianReport rep = RunGuardian(cfg, p[0]);
  ::close(p[0]);
  EXPECT_TRUE(rep.released);
  EXPECT_FALSE(rep.acted);
  const auto reqs = app.requests();
  ASSERT_EQ(reqs.size(), 3u);  // zero sticks, no abort or RTH
  for (const auto& q : reqs) EXPECT_EQ(q.uri, "/send/stick");
}

TEST(RunGuardian, HoverIsAbortMission) {
  testing::TestServer app([](const AppRequest& q) { return AppReply("Received: " + q.uri); });
  GuardianConfig cfg;
  cfg.client.host = "127.0.0.1";
  cfg.client.http_port = app.port();
  cfg.zero_repeats = 1;
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  ::close(p[1]);
  RunGuardian(cfg, p[0]);
  ::close(p[0]);
  const auto reqs = app.requests();
  ASSERT_EQ(reqs.size(), 2u);
  EXPECT_FALSE(reqs[0].has_token);
  EXPECT_EQ(reqs[1].uri, "/send/abortMission");
}

TEST(GuardianProcess, ReleaseReapsTheChild) {
  GuardianProcess g({"/bin/cat"});  // cat exits at EOF, as the guardian does
  EXPECT_GT(g.pid(), 0);
  g.Release();
  EXPECT_EQ(g.pid(), -1);
}

}  // namespace
}  // namespace doac::wildbridge
