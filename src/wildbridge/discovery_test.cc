#include "wildbridge/discovery.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "core/error.h"
#include "wildbridge/net.h"

namespace doac::wildbridge {
namespace {

TEST(Discovery, ParsesRepliesWithColonsInTheName) {
  DiscoveryReply r;
  std::string err;
  ASSERT_TRUE(ParseDiscoveryReply("WILDBRIDGE_HERE:10.0.0.5:drone:7", &r, &err));
  EXPECT_EQ(r.ip, "10.0.0.5");
  EXPECT_EQ(r.drone_name, "drone:7");
  EXPECT_FALSE(ParseDiscoveryReply("HELLO", &r, &err));
  EXPECT_FALSE(ParseDiscoveryReply("WILDBRIDGE_HERE:notanip:x", &r, &err));
  EXPECT_TRUE(IsDiscoverRequest(" DISCOVER_WILDBRIDGE\n"));
  EXPECT_FALSE(IsDiscoverRequest("DISCOVER_WILDBRIDGEX"));
  EXPECT_EQ(FormatDiscoveryReply("1.2.3.4", "d"), "WILDBRIDGE_HERE:1.2.3.4:d");
}

TEST(Discovery, FindsAResponderOverUdp) {
  Fd app = BindUdp("127.0.0.1", 0);
  const int port = LocalPort(app.get());
  std::atomic<bool> stop{false};
  std::thread t([&] {
    while (!stop) {
      std::string p, host;
      int from_port = 0;
      if (!ReceiveFrom(app.get(), 20, &p, &host, &from_port)) continue;
      SendTo(app.get(), host, from_port, "noise");  // ignored by the client
      if (IsDiscoverRequest(p)) {
        SendTo(app.get(), host, from_port, FormatDiscoveryReply("127.0.0.1", "drone_1"));
      }
    }
  });
  const DiscoveryReply r = Discover("127.0.0.1", port, 2);
  stop = true;
  t.join();
  EXPECT_EQ(r.ip, "127.0.0.1");
  EXPECT_EQ(r.drone_name, "drone_1");
}

TEST(Discovery, NobodyAnswersIsOneLine) {
  Fd quiet = BindUdp("127.0.0.1", 0);
  try {
    Discover("127.0.0.1", LocalPort(quiet.get()), 0.3);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no app answered"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace doac::wildbridge
