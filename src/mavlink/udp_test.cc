#include "mavlink/udp.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace doac::mavlink {
namespace {

// A second process (here: a second socket) must not be able to bind a port
// that a vehicle link listens on and steal its setpoints.
TEST(UdpLink, ListeningPortIsExclusiveAndTheErrorNamesIt) {
  UdpLink first("udp://:0", 255, 190);
  const int port = first.local_port();
  ASSERT_GT(port, 0);
  try {
    UdpLink second("udp://:" + std::to_string(port), 255, 191);
    FAIL() << "a second bind of port " << port << " succeeded";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("port " + std::to_string(port)), std::string::npos) << what;
    EXPECT_NE(what.find("in use"), std::string::npos) << what;
  }
}

TEST(UdpLink, MessagesFlowBothWaysOnLoopback) {
  UdpLink server("udp://:0", 1, 1);
  UdpLink client("udp://127.0.0.1:" + std::to_string(server.local_port()), 255, 190);
  EXPECT_FALSE(server.has_peer());
  Heartbeat hb;
  hb.type = kMavTypeGcs;
  ASSERT_TRUE(client.Send(hb));
  std::vector<Received> got = server.Poll(2000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<Heartbeat>(got[0].msg));
  EXPECT_EQ(got[0].frame.sysid, 255);
  EXPECT_TRUE(server.has_peer());  // answers whoever spoke last
  ASSERT_TRUE(server.Send(hb));
  EXPECT_EQ(client.Poll(2000).size(), 1u);
}

}  // namespace
}  // namespace doac::mavlink
