#include "arsdk/net.h"

#include <gtest/gtest.h>

#include <thread>

#include "core/error.h"

namespace doac::arsdk {
namespace {

TEST(ArsdkNet, ParsesHostPort) {
  HostPort a = ParseHostPort("192.168.42.1", 44444, "--vehicle");
  EXPECT_EQ(a.host, "192.168.42.1");
  EXPECT_EQ(a.port, 44444);
  a = ParseHostPort(":0", 44444, "--arsdk");
  EXPECT_EQ(a.host, "");
  EXPECT_EQ(a.port, 0);
  a = ParseHostPort("0.0.0.0:5000", 1, "--arsdk");
  EXPECT_EQ(a.host, "");
  EXPECT_EQ(a.port, 5000);
  EXPECT_THROW(ParseHostPort("host:port", 1, "--arsdk"), Error);
  EXPECT_THROW(ParseHostPort("host:70000", 1, "--arsdk"), Error);
}

TEST(ArsdkNet, DiscoveryJsonBothForms) {
  DiscoveryRequest r;
  std::string err;
  ASSERT_TRUE(ParseDiscoveryRequest(
      R"({"controller_type":"computer","controller_name":"node-bebop","d2c_port":"43210"})", &r,
      &err))
      << err;
  EXPECT_EQ(r.d2c_port, 43210);
  EXPECT_EQ(r.controller_name, "node-bebop");
  DiscoveryRequest q;
  q.d2c_port = 9988;
  ASSERT_TRUE(ParseDiscoveryRequest(EncodeDiscoveryRequest(q), &r, &err));
  EXPECT_EQ(r.d2c_port, 9988);
  EXPECT_FALSE(ParseDiscoveryRequest("{\"d2c_port\": 0}", &r, &err));
  EXPECT_FALSE(ParseDiscoveryRequest("not json", &r, &err));
  EXPECT_FALSE(ParseDiscoveryRequest("[1]", &r, &err));
  DiscoveryReply rep;
  rep.c2d_port = 2233;
  const std::string text = EncodeDiscoveryReply(rep);
  EXPECT_EQ(text.back(), '\0');
  DiscoveryReply back;
  ASSERT_TRUE(ParseDiscoveryReply(text, &back, &err)) << err;
  EXPECT_EQ(back.c2d_port, 2233);
  ASSERT_TRUE(ParseDiscoveryReply("{\"status\": -1}", &back, &err));
  EXPECT_EQ(back.status, -1);
}

TEST(ArsdkNet, HandshakeOverLoopbackThenUdp) {
  UdpSocket drone_udp(0, "127.0.0.1");
  DiscoveryServer server("127.0.0.1", 0, drone_udp.port());
  std::vector<DiscoveryServer::Handshake> got;
  std::thread t([&] {
    for (int i = 0; i < 50 && got.empty(); ++i) got = server.Poll(100);
  });
  UdpSocket ctl_udp(0, "127.0.0.1");
  DiscoveryRequest req;
  req.d2c_port = ctl_udp.port();
  const DiscoveryReply rep = Discover("127.0.0.1", server.port(), req, 5.0);
  t.join();
  EXPECT_EQ(rep.c2d_port, drone_udp.port());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].host, "127.0.0.1");
  EXPECT_EQ(got[0].request.d2c_port, ctl_udp.port());
  // The drone now sends to the controller's d2c port.
  drone_udp.SetPeer(got[0].host, got[0].request.d2c_port);
  ASSERT_TRUE(drone_udp.Send({1, 2, 3}));
  const auto d = ctl_udp.Receive(2000);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].bytes, (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_EQ(d[0].port, drone_udp.port());
}

TEST(ArsdkNet, NoDroneIsAClearError) {
  // A port nobody listens on: connection refused, named in the message.
  int port;
  {
    DiscoveryServer s("127.0.0.1", 0, 1);
    port = s.port();
  }
  try {
    Discover("127.0.0.1", port, DiscoveryRequest{}, 1.0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(port)), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace doac::arsdk
