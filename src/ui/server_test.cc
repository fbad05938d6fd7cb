#include "ui/server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "ui/test_util.h"

namespace doac::ui {
namespace {

constexpr const char* kToken = "0123456789abcdef0123456789abcdef";

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    LiveServerConfig cfg;
    cfg.port = 0;
    cfg.token = kToken;
    cfg.max_video_fps = 1000;  // no pacing in tests
    server_ = std::make_unique<LiveServer>(cfg, &live_);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(5);
  }
  void Publish(int64_t k, cv::Scalar colour) {
    LiveFrame f;
    f.frame_idx = k;
    f.width = 320, f.height = 180;
    f.image = cv::Mat(180, 320, CV_8UC3, colour);
    f.out.state = MissionState::kApproach;
    live_.PublishFrame(f);
  }
  static std::string WithToken(const std::string& path) {
    return path + (path.find('?') == std::string::npos ? "?" : "&") + "token=" + kToken;
  }
  LiveState live_;
  std::unique_ptr<LiveServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ServerTest, EveryRequestWithoutTheTokenIs403) {
  for (const char* path : {"/", "/api/state", "/api/frame", "/api/captures", "/api/plan",
                           "/api/events", "/captures/x.jpg"}) {
    auto r = client_->Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 403) << path;
    r = client_->Get(std::string(path) + "?token=0123456789abcdef0123456789abcdeX");
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 403) << path;
  }
  auto page = client_->Get(WithToken("/"));
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("doac live"), std::string::npos);
  EXPECT_NE(page->body.find("function doacPlan"), std::string::npos);  // inlined script
  EXPECT_EQ(page->body.find("src=\"common.js\""), std::string::npos);
  EXPECT_EQ(server_->url(),
            "http://127.0.0.1:" + std::to_string(server_->port()) + "/?token=" + kToken);
}

TEST_F(ServerTest, HoldAndResumeNeedTheToken) {
  auto r = client_->Post("/api/hold");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_FALSE(live_.hold_requested());
  r = client_->Post("/api/hold", httplib::Headers{{"Authorization", "Bearer wrong"}}, "",
                    "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_FALSE(live_.hold_requested());
  r = client_->Post("/api/hold", httplib::Headers{{"X-Doac-Token", kToken}}, "", "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(live_.hold_requested());
  r = client_->Post("/api/resume");
  EXPECT_EQ(r->status, 403);
  EXPECT_TRUE(live_.hold_requested());
  r = client_->Post(WithToken("/api/resume"));
  EXPECT_EQ(r->status, 200);
  EXPECT_FALSE(live_.hold_requested());
}

TEST_F(ServerTest, HoldWithoutABodyIsAnsweredAtOnce) {
  // `curl -X POST` sends no Content-Length; the answer must not wait for EOF.
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(server_->port()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  const std::string req =
      std::string("POST /api/hold HTTP/1.1\r\nHost: x\r\nX-Doac-Token: ") + kToken + "\r\n\r\n";
  ASSERT_EQ(write(fd, req.data(), req.size()), static_cast<ssize_t>(req.size()));
  char buf[512];
  const ssize_t n = read(fd, buf, sizeof(buf));  // returns before the 5 s timeout
  close(fd);
  ASSERT_GT(n, 0);
  EXPECT_EQ(std::string(buf, n).rfind("HTTP/1.1 200", 0), 0u);
  EXPECT_TRUE(live_.hold_requested());
}

TEST_F(ServerTest, FramesArriveAsNewestJpegs) {
  // No frame yet: the request waits, then says so.
  Publish(1, cv::Scalar(0, 0, 255));
  auto r = client_->Get(WithToken("/api/frame?after=0"));
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("X-Frame-Seq"), "1");
  cv::Mat img = cv::imdecode(std::vector<uchar>(r->body.begin(), r->body.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 320);
  EXPECT_GT(img.at<cv::Vec3b>(90, 300)[2], 200);  // red frame
  // Three frames later only the newest is sent.
  Publish(2, cv::Scalar(255, 0, 0));
  Publish(3, cv::Scalar(0, 255, 0));
  Publish(4, cv::Scalar(255, 0, 0));
  r = client_->Get(WithToken("/api/frame?after=1"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("X-Frame-Seq"), "4");
  img = cv::imdecode(std::vector<uchar>(r->body.begin(), r->body.end()), cv::IMREAD_COLOR);
  EXPECT_GT(img.at<cv::Vec3b>(90, 300)[0], 200);  // blue
  EXPECT_EQ(server_->frames_encoded(), 2u);
}

TEST_F(ServerTest, AFrameThatNeedsDrawingIsDrawnOnlyWhenShown) {
  std::atomic<int> drawn{0};
  for (int k = 1; k <= 20; ++k) {
    LiveFrame f;
    f.frame_idx = k;
    f.width = 64, f.height = 64;
    f.render = [&drawn] {
      ++drawn;
      return cv::Mat(64, 64, CV_8UC3, cv::Scalar(0, 200, 0));
    };
    live_.PublishFrame(f);
  }
  EXPECT_EQ(drawn.load(), 0);  // publishing draws nothing
  auto r = client_->Get(WithToken("/api/frame?after=0"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  r = client_->Get(WithToken("/api/frame?after=0"));  // same frame again: not redrawn
  EXPECT_EQ(drawn.load(), 1);
}

TEST_F(ServerTest, EventStreamSendsStateAndLog) {
  Publish(7, cv::Scalar(0, 0, 0));
  std::string got;
  auto r = client_->Get(WithToken("/api/events"), [&](const char* data, size_t n) {
    got.append(data, n);
    return got.find("event: log") == std::string::npos ||
           got.find("event: state") == std::string::npos;  // stop once both came
  });
  EXPECT_NE(got.find("event: state\ndata: {"), std::string::npos);
  EXPECT_NE(got.find("\"state\":\"APPROACH\""), std::string::npos);
  EXPECT_NE(got.find("doac: APPROACH"), std::string::npos);
}

TEST_F(ServerTest, ServesOnlyPublishedCaptureFiles) {
  const std::string dir = testing_util::ScratchDir();
  WriteFileAtomic(dir + "/capture_000009.jpg", "JPEGBYTES");
  WriteFileAtomic(dir + "/secret.jpg", "NO");
  CaptureRecord rec;
  rec.frame_idx = 9;
  live_.PublishCapture(rec, {dir + "/capture_000009.jpg", "", dir + "/capture_000009.json"});
  auto r = client_->Get(WithToken("/captures/capture_000009.jpg"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->body, "JPEGBYTES");
  EXPECT_EQ(client_->Get(WithToken("/captures/secret.jpg"))->status, 404);
  EXPECT_EQ(client_->Get(WithToken("/captures/..%2Fsecret.jpg"))->status, 404);
  auto caps = client_->Get(WithToken("/api/captures"));
  EXPECT_EQ(Json::parse(caps->body)[0]["frame"], 9);
}

// A connected TCP socket to the server, or -1.
int Connect(int port, int rcvbuf = 0) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  if (rcvbuf > 0) setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Sends `req` on a new connection and reads the whole answer (until close).
std::string Exchange(int port, const std::string& req) {
  const int fd = Connect(port);
  if (fd < 0) return "";
  if (write(fd, req.data(), req.size()) != static_cast<ssize_t>(req.size())) {
    close(fd);
    return "";
  }
  std::string got;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd, buf, sizeof(buf))) > 0) got.append(buf, n);
  close(fd);
  return got;
}

TEST_F(ServerTest, HoldAnswersWhileEveryOtherConnectionStalls) {
  const int port = server_->port();
  std::vector<int> open;
  for (int i = 0; i < 200; ++i) open.push_back(Connect(port));  // idle: send nothing
  const std::string half = "GET " + WithToken("/api/state") + " HTTP/1.1\r\nHost: x\r\n";
  for (int i = 0; i < 200; ++i) {  // half-sent: no blank line, ever
    const int fd = Connect(port);
    open.push_back(fd);
    if (fd >= 0) {
      EXPECT_EQ(write(fd, half.data(), half.size()), static_cast<ssize_t>(half.size()));
    }
  }
  const std::string sse = "GET " + WithToken("/api/events") + " HTTP/1.1\r\nHost: x\r\n\r\n";
  for (int i = 0; i < 8; ++i) {  // slow viewers: never read what is streamed
    const int fd = Connect(port, 1024);
    open.push_back(fd);
    if (fd >= 0) {
      EXPECT_EQ(write(fd, sse.data(), sse.size()), static_cast<ssize_t>(sse.size()));
    }
  }
  for (int fd : open) ASSERT_GE(fd, 0);

  const std::string hold = std::string("POST /api/hold HTTP/1.1\r\nHost: x\r\nX-Doac-Token: ") +
                           kToken + "\r\nContent-Length: 0\r\n\r\n";
  std::vector<double> ms;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string answer = Exchange(port, hold);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    EXPECT_EQ(answer.rfind("HTTP/1.1 200", 0), 0u) << answer;
    EXPECT_NE(answer.find("{\"hold\":true}"), std::string::npos) << answer;
  }
  std::sort(ms.begin(), ms.end());
  EXPECT_LT(ms[2], 100.0) << "median Hold answer time";
  EXPECT_LT(ms.back(), 1000.0) << "slowest Hold answer time";
  EXPECT_TRUE(live_.hold_requested());
  // The rest of the view still answers too: the stalled ones hold no worker.
  auto state = client_->Get(WithToken("/api/state"));
  ASSERT_TRUE(state);
  EXPECT_EQ(state->status, 200);
  for (int fd : open) close(fd);
}

TEST_F(ServerTest, TheTokenIsCheckedBeforeAnyBody) {
  // A body announced but never sent: the 403 comes at once, not after it.
  const std::string answer = Exchange(
      server_->port(), "POST /api/hold HTTP/1.1\r\nHost: x\r\nContent-Length: 1000000\r\n\r\n");
  EXPECT_EQ(answer.rfind("HTTP/1.1 403", 0), 0u) << answer;
  EXPECT_FALSE(live_.hold_requested());
}

TEST_F(ServerTest, AnOversizedOrBrokenHeadIsRefused) {
  const std::string big = "GET /?token=" + std::string(kToken) +
                          " HTTP/1.1\r\nX-Pad: " + std::string(40000, 'a') + "\r\n\r\n";
  EXPECT_EQ(Exchange(server_->port(), big).rfind("HTTP/1.1 431", 0), 0u);
  EXPECT_EQ(Exchange(server_->port(), "\x16\x03\x01 not http\r\n\r\n").rfind("HTTP/1.1 400", 0),
            0u);
}

TEST(UiServer, AHeadThatNeverEndsIsClosedAfterItsTimeout) {
  LiveState live;
  LiveServerConfig cfg;
  cfg.port = 0;
  cfg.head_timeout_s = 0.2;
  LiveServer server(cfg, &live);
  const int fd = Connect(server.port());
  ASSERT_GE(fd, 0);
  const std::string part = "GET / HTTP/1.1\r\nHost: x\r\n";
  ASSERT_EQ(write(fd, part.data(), part.size()), static_cast<ssize_t>(part.size()));
  const auto t0 = std::chrono::steady_clock::now();
  char c;
  EXPECT_EQ(read(fd, &c, 1), 0) << "closed, not timed out after 5 s";
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
  close(fd);
}

TEST(UiAddress, ParsesHostAndPort) {
  EXPECT_EQ(ParseUiAddress("8080").host, "127.0.0.1");
  EXPECT_EQ(ParseUiAddress("8080").port, 8080);
  EXPECT_EQ(ParseUiAddress(":0").port, 0);
  const LiveServerConfig c = ParseUiAddress("0.0.0.0:9000");
  EXPECT_EQ(c.host, "0.0.0.0");
  EXPECT_EQ(c.port, 9000);
  for (const char* bad : {"", "host:", "x:70000", "a b:80", "80a"}) {
    EXPECT_THROW(ParseUiAddress(bad), Error) << bad;
  }
  EXPECT_EQ(NewAccessToken().size(), 32u);
  EXPECT_NE(NewAccessToken(), NewAccessToken());
}

TEST(UiServer, APortInUseIsOneClearError) {
  LiveState live;
  LiveServerConfig cfg;
  cfg.port = 0;
  LiveServer first(cfg, &live);
  cfg.port = first.port();
  try {
    LiveServer second(cfg, &live);
    FAIL() << "bound twice";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(first.port())), std::string::npos);
  }
}

}  // namespace
}  // namespace doac::ui
