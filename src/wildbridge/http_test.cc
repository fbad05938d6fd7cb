#include "wildbridge/http.h"

#include <gtest/gtest.h>
#include <sys/socket.h>

#include "wildbridge/test_server.h"

namespace doac::wildbridge {
namespace {

TEST(HttpReply, ParsesTheAppsLfOnlyReply) {
  HttpReply r;
  std::string err;
  ASSERT_EQ(ParseHttpReply(AppReply("Takeoff command sent."), false, &r, &err), 1) << err;
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "Takeoff command sent.");
  EXPECT_EQ(r.Field("content-type"), "text/plain");
  EXPECT_EQ(r.Field("Access-Control-Allow-Methods"), "GET, POST, OPTIONS");
}

TEST(HttpReply, ParsesCrlfAndWaitsForTheBody) {
  const std::string full = "HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello";
  HttpReply r;
  std::string err;
  EXPECT_EQ(ParseHttpReply(full.substr(0, 20), false, &r, &err), 0);
  EXPECT_EQ(ParseHttpReply(full.substr(0, full.size() - 2), false, &r, &err), 0);
  EXPECT_EQ(ParseHttpReply(full.substr(0, full.size() - 2), true, &r, &err), -1);
  EXPECT_NE(err.find("shorter"), std::string::npos);
  ASSERT_EQ(ParseHttpReply(full, false, &r, &err), 1);
  EXPECT_EQ(r.body, "hello");
}

TEST(HttpReply, RefusesWhatIsNotHttp) {
  HttpReply r;
  std::string err;
  EXPECT_EQ(ParseHttpReply("SSH-2.0-OpenSSH_9.2\r\n", false, &r, &err), -1);
  EXPECT_NE(err.find("not an HTTP reply"), std::string::npos);
  EXPECT_EQ(ParseHttpReply("", true, &r, &err), -1);
  EXPECT_EQ(ParseHttpReply("HTTP/1.1 200 OK\nContent-Length: x\n\n", false, &r, &err), -1);
  EXPECT_NE(err.find("Content-Length"), std::string::npos);
  EXPECT_EQ(ParseHttpReply("HTTP/1.1 200 OK\nContent-Length: 99999999999\n\n", false, &r, &err),
            -1);
}

TEST(HttpRequest, RoundTripOverARealSocket) {
  testing::TestServer server([](const AppRequest& q) { return AppReply("got " + q.body); });
  const HttpResult h = HttpRequest("127.0.0.1", server.port(), "POST", "/send/stick",
                                   "0.1,0.2,0.3,0.4", {{"X-Safety-Token", "98"}}, 2);
  ASSERT_TRUE(h.ok()) << h.error;
  EXPECT_EQ(h.reply.body, "got 0.1,0.2,0.3,0.4");
  const auto reqs = server.requests();
  ASSERT_EQ(reqs.size(), 1u);
  EXPECT_EQ(reqs[0].method, "POST");
  EXPECT_EQ(reqs[0].uri, "/send/stick");
  EXPECT_TRUE(reqs[0].has_token);
  EXPECT_EQ(reqs[0].token, "98");
}

TEST(HttpRequest, AServerThatNeverAnswersTimesOut) {
  testing::TestServer server([](const AppRequest&) { return std::string(); });
  const double t0 = Monotonic();
  const HttpResult h = HttpRequest("127.0.0.1", server.port(), "POST", "/send/land", "", {}, 0.3);
  EXPECT_EQ(h.code, HttpResult::kNoReply);
  EXPECT_NE(h.error.find("no reply"), std::string::npos) << h.error;
  EXPECT_LT(Monotonic() - t0, 2.0);
}

TEST(HttpRequest, NoServerIsNoConnect) {
  Fd l = ListenTcp("127.0.0.1", 0);
  const int port = LocalPort(l.get());
  l.reset();  // nobody listens there now
  const HttpResult h = HttpRequest("127.0.0.1", port, "GET", "/config", "", {}, 0.5);
  EXPECT_EQ(h.code, HttpResult::kNoConnect);
}

TEST(ReadAppRequest, FewerThanThreePartsGetsNoReply) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  Fd a(sv[0]), b(sv[1]);
  ASSERT_TRUE(SendAll(a.get(), "GET /config\n\n", Monotonic() + 1));
  std::atomic<bool> stop{false};
  AppRequest req;
  EXPECT_EQ(ReadAppRequest(b.get(), stop, &req), AppRead::kNoReply);
}

TEST(ReadAppRequest, ContentLengthIsACaseInsensitivePrefixAndGarbageIsZero) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  Fd a(sv[0]), b(sv[1]);
  std::atomic<bool> stop{false};
  AppRequest req;
  ASSERT_TRUE(
      SendAll(a.get(), "POST /send/stick HTTP/1.1\ncontent-length: 7\n\n1,2,3,4", Monotonic() + 1));
  ASSERT_EQ(ReadAppRequest(b.get(), stop, &req), AppRead::kRequest);
  EXPECT_EQ(req.body, "1,2,3,4");
  ASSERT_TRUE(SendAll(a.get(), "POST /send/stick HTTP/1.1\nContent-Length: seven\n\n1,2,3,4",
                      Monotonic() + 1));
  ASSERT_EQ(ReadAppRequest(b.get(), stop, &req), AppRead::kRequest);
  EXPECT_EQ(req.body, "");  // toIntOrNull ?: 0
}

}  // namespace
}  // namespace doac::wildbridge
