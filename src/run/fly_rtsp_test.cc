// RTSP input, as from a Parrot Anafi (rtsp://192.168.53.1/live): ffmpeg
// serves a test video on 127.0.0.1 and the media video source reads it back
// in latest-only mode, the way `doac fly` opens live streams. Skips only when
// ffmpeg is not installed; a server that does not come up fails the test.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "media/video_source.h"

namespace doac {
namespace {

int FreeTcpPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(FlyRtsp, ReadsAStreamServedOnLoopback) {
  if (::system("command -v ffmpeg >/dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg not installed";
  const std::string dir = ::testing::TempDir() + "/doac_fly_rtsp_" + std::to_string(::getpid());
  MakeDirs(dir);
  const std::string video = dir + "/clip.avi";
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(320, 240));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 90; ++i) {
      cv::Mat f(240, 320, CV_8UC3, cv::Scalar(0, 120, 0));
      cv::circle(f, cv::Point(40 + 2 * i, 120), 20, cv::Scalar(0, 0, 255), cv::FILLED);
      w.write(f);
    }
  }
  const int port = FreeTcpPort();
  const std::string url = "rtsp://127.0.0.1:" + std::to_string(port) + "/live";
  const bool gst = ::system(
                       "/usr/bin/python3 -c \"import gi; gi.require_version('GstRtspServer', "
                       "'1.0')\" >/dev/null 2>&1") == 0;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = dir + "/ffmpeg.log";
    FILE* f = std::fopen(log.c_str(), "w");
    if (f) {
      ::dup2(fileno(f), 1);
      ::dup2(fileno(f), 2);
    }
    // GStreamer's RTSP server (tests/rtsp/serve.py) when Debian's python3-gi
    // has it; otherwise ffmpeg's listening RTSP muxer.
    if (gst) {
      const std::string script = std::string(DOAC_SOURCE_DIR) + "/tests/rtsp/serve.py";
      const std::string port_s = std::to_string(port);
      ::execl("/usr/bin/python3", "python3", script.c_str(), port_s.c_str(),
              static_cast<char*>(nullptr));
    }
    ::execlp("ffmpeg", "ffmpeg", "-hide_banner", "-loglevel", "warning", "-re", "-stream_loop",
             "-1", "-i", video.c_str(), "-an", "-c:v", "mpeg4", "-q:v", "5", "-f", "rtsp",
             "-rtsp_transport", "tcp", "-rtsp_flags", "listen", url.c_str(),
             static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The server needs a moment to listen; retry opening for a few seconds.
  std::unique_ptr<VideoSource> src;
  std::string last_error;
  VideoSourceOptions o;
  o.latest_only = true;
  for (int attempt = 0; attempt < 20 && !src; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) break;  // ffmpeg gave up
    try {
      src = OpenVideoSource(url, o);
    } catch (const Error& e) {
      last_error = e.what();
    }
  }
  if (!src) {
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
    // ffmpeg is here, so a server that never comes up is a failure, not a skip.
    FAIL() << "RTSP server did not come up: " << last_error << "\n"
           << ReadFile(dir + "/ffmpeg.log");
  }
  EXPECT_TRUE(src->live());
  VideoFrame f;
  int got = 0;
  int64_t last_index = 0;
  for (int i = 0; i < 20; ++i) {
    if (!src->Read(&f)) break;
    EXPECT_EQ(f.bgr.cols, 320);
    EXPECT_EQ(f.bgr.rows, 240);
    EXPECT_GT(f.index, last_index);
    last_index = f.index;
    ++got;
  }
  src.reset();
  ::kill(pid, SIGTERM);
  ::waitpid(pid, nullptr, 0);
  EXPECT_GE(got, 10);
}

}  // namespace
}  // namespace doac
