#include "ui/server.h"

#include <httplib.h>
#include <poll.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "ui/http_gate.h"
#include "ui/overlay.h"

namespace doac::ui {

extern const char kLiveHtml[];
extern const char kCommonJs[];
extern const char kStyleCss[];

namespace {

using Clock = std::chrono::steady_clock;

// Equal strings in time independent of where they differ.
bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size() || a.empty()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

void Replace(std::string* s, const std::string& from, const std::string& to) {
  const size_t at = s->find(from);
  if (at != std::string::npos) s->replace(at, from.size(), to);
}

bool ValidHost(const std::string& h) {
  if (h.empty()) return false;
  for (char c : h) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == ':')) {
      return false;
    }
  }
  return true;
}

}  // namespace

// httplib's routing and response writing, fed one request at a time by the
// gate (which owns the sockets and the threads): process_request is what
// httplib's own accept loop runs per request. (Outside the anonymous
// namespace: LiveServer::Impl holds one.)
class RouteTable : public httplib::Server {
 public:
  bool ServeOne(httplib::Stream& strm, bool close_connection, bool* closed) {
    bool c = false;
    const bool ok = process_request(strm, close_connection, c, nullptr);
    *closed = c;
    return ok;
  }
  // A chunked stream (the event stream) goes on while this is a valid socket.
  void MarkRunning(int listen_fd) { svr_sock_ = listen_fd; }
  void MarkStopping() { svr_sock_ = INVALID_SOCKET; }
};

namespace {

// One request's view of a gate connection for httplib: the bytes the gate
// has read come first, then the socket, with read and write timeouts.
class GateStream : public httplib::Stream {
 public:
  GateStream(GateConnection* conn, int read_ms, int write_ms)
      : c_(conn), read_ms_(read_ms), write_ms_(write_ms) {}
  ~GateStream() override { c_->buffered.erase(0, used_); }

  bool is_readable() const override {
    return used_ < c_->buffered.size() || Wait(POLLIN, read_ms_);
  }
  bool is_writable() const override { return Wait(POLLOUT, write_ms_); }

  ssize_t read(char* ptr, size_t size) override {
    if (used_ == c_->buffered.size()) {
      c_->buffered.clear();
      used_ = 0;
      if (!Wait(POLLIN, read_ms_)) return -1;
      char buf[4096];
      const ssize_t n = recv(c_->fd, buf, sizeof(buf), 0);
      if (n <= 0) return n;
      c_->buffered.assign(buf, static_cast<size_t>(n));
    }
    const size_t k = std::min(size, c_->buffered.size() - used_);
    std::memcpy(ptr, c_->buffered.data() + used_, k);
    used_ += k;
    return static_cast<ssize_t>(k);
  }

  ssize_t write(const char* ptr, size_t size) override {
    size_t sent = 0;
    while (sent < size) {
      if (!Wait(POLLOUT, write_ms_)) return -1;
      const ssize_t n = send(c_->fd, ptr + sent, size - sent, MSG_NOSIGNAL);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n <= 0) return -1;
      sent += static_cast<size_t>(n);
    }
    return static_cast<ssize_t>(size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = c_->peer;
    port = 0;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip.clear();
    port = 0;
  }
  socket_t socket() const override { return c_->fd; }

 private:
  bool Wait(short events, int ms) const {
    pollfd p{c_->fd, events, 0};
    int n;
    do {
      n = poll(&p, 1, ms);
    } while (n < 0 && errno == EINTR);
    return n > 0 && (p.revents & events) != 0;
  }

  GateConnection* c_;
  size_t used_ = 0;
  int read_ms_;
  int write_ms_;
};

}  // namespace

LiveServerConfig ParseUiAddress(const std::string& value, const std::string& flag) {
  LiveServerConfig cfg;
  std::string port = value;
  const size_t colon = value.rfind(':');
  if (colon != std::string::npos) {
    if (colon > 0) cfg.host = value.substr(0, colon);
    port = value.substr(colon + 1);
    if (cfg.host.size() > 2 && cfg.host.front() == '[' && cfg.host.back() == ']') {
      cfg.host = cfg.host.substr(1, cfg.host.size() - 2);
    }
  }
  const auto bad = [&](const std::string& why) {
    return Error(flag + " " + value + ": " + why + " (expected HOST:PORT, :PORT or PORT)");
  };
  if (!ValidHost(cfg.host)) throw bad("bad host");
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos) {
    throw bad("bad port");
  }
  cfg.port = std::stoi(port);
  if (cfg.port > 65535) throw bad("port above 65535");
  return cfg;
}

std::string NewAccessToken() {
  std::random_device rd;  // /dev/urandom on Linux
  char buf[33];
  for (int i = 0; i < 4; ++i) std::snprintf(buf + 8 * i, 9, "%08x", rd());
  return std::string(buf, 32);
}

std::string InlineAssets(const std::string& html) {
  std::string s = html;
  Replace(&s, "<link rel=\"stylesheet\" href=\"style.css\">",
          std::string("<style>\n") + kStyleCss + "</style>");
  Replace(&s, "<script src=\"common.js\"></script>",
          std::string("<script>\n") + kCommonJs + "</script>");
  return s;
}

std::string LivePageHtml() { return InlineAssets(kLiveHtml); }

struct LiveServer::Impl {
  LiveServerConfig cfg;
  LiveState* live = nullptr;
  RouteTable http;
  std::unique_ptr<HttpGate> gate;  // after `http`: its workers use it
  std::string page;
  std::atomic<int> streams{0};  // open event streams
  int max_streams = 1;

  // The newest encoded frame, shared by every viewer.
  std::mutex enc_mu;
  uint64_t enc_seq = 0;
  std::string enc_jpeg;
  Clock::time_point enc_time;
  std::atomic<uint64_t> encoded{0};

  bool Authorized(const HttpHead& head) const {
    if (SameToken(head.QueryParam("token"), cfg.token)) return true;
    if (SameToken(head.Field("X-Doac-Token"), cfg.token)) return true;
    const std::string auth = head.Field("Authorization");
    const std::string bearer = "Bearer ";
    return auth.compare(0, bearer.size(), bearer) == 0 &&
           SameToken(auth.substr(bearer.size()), cfg.token);
  }

  // On the gate's thread, before any body is read: the token, then Hold and
  // Resume answered at once, so they never wait for a worker.
  GateVerdict Classify(const HttpHead& head) {
    if (!Authorized(head)) {
      return GateVerdict::Reply(403, "text/plain",
                                "403 forbidden: missing or invalid access token\n");
    }
    if (head.method == "POST" && (head.path == "/api/hold" || head.path == "/api/resume")) {
      const bool on = head.path == "/api/hold";
      live->RequestHold(on);
      return GateVerdict::Reply(200, "application/json", Json{{"hold", on}}.dump());
    }
    if (head.path == "/api/events") {
      if (streams.fetch_add(1) >= max_streams) {
        --streams;
        return GateVerdict::Reply(503, "text/plain", "503 too many live viewers\n");
      }
    }
    return GateVerdict::Dispatch();
  }

  // On a worker: one request through httplib's routes.
  bool Serve(const HttpHead& head, GateConnection* conn) {
    bool closed = false;
    bool ok = false;
    {
      GateStream strm(conn, 5000, 5000);
      ok = http.ServeOne(strm, head.WantsClose(), &closed);
    }
    const bool stream = head.path == "/api/events";
    if (stream) --streams;
    return ok && !closed && !stream && !head.WantsClose();
  }

  // The JPEG of the newest frame, encoding it when no viewer has yet
  // (at most max_video_fps times a second). Returns its sequence number.
  uint64_t Encoded(std::string* jpeg) {
    std::lock_guard<std::mutex> lock(enc_mu);
    if (live->frame_seq() > enc_seq) {
      const auto period = std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(1.0 / std::max(0.1, cfg.max_video_fps)));
      std::this_thread::sleep_until(enc_time + period);
      uint64_t seq = 0;
      const LiveFrame f = live->LatestFrame(&seq);
      cv::Mat picture = f.image;
      if (picture.empty() && f.render) picture = f.render();
      std::vector<uchar> buf;
      cv::imencode(".jpg", DrawOverlay(f, picture, cfg.video_width), buf,
                   {cv::IMWRITE_JPEG_QUALITY, cfg.jpeg_quality});
      enc_jpeg.assign(reinterpret_cast<const char*>(buf.data()), buf.size());
      enc_seq = seq;
      enc_time = Clock::now();
      ++encoded;
    }
    *jpeg = enc_jpeg;
    return enc_seq;
  }

  void Routes() {
    // The token, Hold and Resume are the gate's (Classify).
    http.set_pre_routing_handler([](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      return httplib::Server::HandlerResponse::Unhandled;
    });
    http.Get("/", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(page, "text/html; charset=utf-8");
    });
    http.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(live->StateJson().dump(), "application/json");
    });
    http.Get("/api/plan", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(live->PlanJson().dump(), "application/json");
    });
    http.Get("/api/captures", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(live->CapturesJson().dump(), "application/json");
    });
    http.Get("/api/log", [this](const httplib::Request& req, httplib::Response& res) {
      const int64_t after =
          req.has_param("after") ? std::atoll(req.get_param_value("after").c_str()) : 0;
      res.set_content(live->EventsJson(after).dump(), "application/json");
    });
    http.Get("/api/frame", [this](const httplib::Request& req, httplib::Response& res) {
      const uint64_t after = req.has_param("after")
                                 ? std::strtoull(req.get_param_value("after").c_str(), nullptr, 10)
                                 : 0;
      if (!live->WaitForFrame(after, 2.0)) {
        res.status = 204;
        return;
      }
      std::string jpeg;
      const uint64_t seq = Encoded(&jpeg);
      res.set_header("X-Frame-Seq", std::to_string(seq));
      res.set_content(std::move(jpeg), "image/jpeg");
    });
    http.Get(R"(/captures/([A-Za-z0-9_.\-]+))",
             [this](const httplib::Request& req, httplib::Response& res) {
               const std::string path = live->CaptureFilePath(req.matches[1]);
               std::string bytes;
               try {
                 if (!path.empty()) bytes = ReadFile(path);
               } catch (const Error&) {
                 bytes.clear();  // still being written
               }
               if (bytes.empty()) {
                 res.status = 404;
                 return;
               }
               res.set_content(std::move(bytes), "image/jpeg");
             });
    http.Get("/api/events", [this](const httplib::Request& req, httplib::Response& res) {
      int64_t after_event =
          req.has_param("after") ? std::atoll(req.get_param_value("after").c_str()) : 0;
      uint64_t sent_seq = ~0ull;  // the first state goes out at once
      auto next = Clock::now();
      res.set_chunked_content_provider(
          "text/event-stream",
          [this, after_event, sent_seq, next](size_t, httplib::DataSink& sink) mutable {
            std::this_thread::sleep_until(next);
            next = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(1.0 / cfg.state_hz));
            const uint64_t have = sent_seq == ~0ull ? 0 : sent_seq;
            if (sent_seq != ~0ull) live->WaitForFrame(have, 1.0);
            std::string out;
            const Json state = live->StateJson();
            const uint64_t seq = state["seq"].get<uint64_t>();
            if (seq != sent_seq || state["ended"].get<bool>()) {
              out += "event: state\ndata: " + state.dump() + "\n\n";
              sent_seq = seq;
            }
            for (const Json& e : live->EventsJson(after_event)) {
              out += "event: log\ndata: " + e.dump() + "\n\n";
              after_event = e["seq"].get<int64_t>();
            }
            if (out.empty()) out = ": idle\n\n";  // keeps proxies and the browser awake
            return sink.write(out.data(), out.size());
          });
    });
  }
};

LiveServer::LiveServer(const LiveServerConfig& cfg, LiveState* live)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.cfg = cfg;
  if (m.cfg.token.empty()) m.cfg.token = NewAccessToken();
  m.live = live;
  m.page = LivePageHtml();
  m.Routes();
  HttpGateConfig gc;
  gc.host = cfg.host;
  gc.port = cfg.port;
  gc.head_timeout_s = cfg.head_timeout_s;
  gc.max_per_client = cfg.max_per_client;
  gc.workers = std::max(4, cfg.threads);
  m.max_streams = gc.workers - 2;  // two workers stay for everything else
  try {
    m.gate = std::make_unique<HttpGate>(
        gc, [&m](const HttpHead& head, const std::string&) { return m.Classify(head); },
        [&m](const HttpHead& head, GateConnection* conn) { return m.Serve(head, conn); });
  } catch (const Error& e) {
    throw Error("--ui " + cfg.host + ":" + std::to_string(cfg.port) + ": " + e.what());
  }
  m.http.MarkRunning(m.gate->listen_fd());
}

LiveServer::~LiveServer() {
  impl_->live->Close();
  impl_->http.MarkStopping();
  impl_->gate.reset();
}

int LiveServer::port() const { return impl_->gate->port(); }
const std::string& LiveServer::token() const { return impl_->cfg.token; }

std::string LiveServer::url() const {
  const std::string& h = impl_->cfg.host;
  const std::string host = h.find(':') != std::string::npos ? "[" + h + "]" : h;
  return "http://" + (host == "0.0.0.0" ? std::string("127.0.0.1") : host) + ":" +
         std::to_string(port()) + "/?token=" + impl_->cfg.token;
}

uint64_t LiveServer::frames_encoded() const { return impl_->encoded.load(); }

}  // namespace doac::ui
