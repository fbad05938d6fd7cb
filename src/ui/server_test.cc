#include "ui/server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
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
