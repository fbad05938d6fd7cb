#include "ui/server.h"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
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
  httplib::Server http;
  std::thread thread;
  int port = 0;
  std::string page;

  // The newest encoded frame, shared by every viewer.
  std::mutex enc_mu;
  uint64_t enc_seq = 0;
  std::string enc_jpeg;
  Clock::time_point enc_time;
  std::atomic<uint64_t> encoded{0};
  std::atomic<bool> listen_returned{false};

  bool Authorized(const httplib::Request& req) const {
    if (req.has_param("token") && SameToken(req.get_param_value("token"), cfg.token)) return true;
    if (SameToken(req.get_header_value("X-Doac-Token"), cfg.token)) return true;
    const std::string auth = req.get_header_value("Authorization");
    const std::string bearer = "Bearer ";
    return auth.compare(0, bearer.size(), bearer) == 0 &&
           SameToken(auth.substr(bearer.size()), cfg.token);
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
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      if (!Authorized(req)) {
        res.status = 403;
        res.set_content("403 forbidden: missing or invalid access token\n", "text/plain");
        return httplib::Server::HandlerResponse::Handled;
      }
      // Hold and resume are answered here, before httplib would read a body:
      // a POST without Content-Length (plain `curl -X POST`) would otherwise
      // wait for the client to close the connection.
      if (req.method == "POST" && (req.path == "/api/hold" || req.path == "/api/resume")) {
        const bool on = req.path == "/api/hold";
        live->RequestHold(on);
        res.set_header("Connection", "close");  // any body it sent stays unread
        res.set_content(Json{{"hold", on}}.dump(), "application/json");
        return httplib::Server::HandlerResponse::Handled;
      }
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
  const int threads = std::max(4, cfg.threads);
  m.http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  // SO_REUSEADDR only: a restarted doac rebinds at once, but a port another
  // process listens on is refused (httplib's default SO_REUSEPORT would
  // share it silently).
  m.http.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  m.http.set_keep_alive_timeout(2);
  m.http.set_read_timeout(5);
  m.http.set_write_timeout(5);
  m.Routes();
  const std::string where = "--ui " + cfg.host + ":" + std::to_string(cfg.port);
  if (cfg.port == 0) {
    m.port = m.http.bind_to_any_port(cfg.host);
    if (m.port <= 0) throw Error(where + ": cannot bind a port on " + cfg.host);
  } else {
    if (!m.http.bind_to_port(cfg.host, cfg.port)) {
      throw Error(where + ": cannot bind (address in use, or not this machine's?)");
    }
    m.port = cfg.port;
  }
  m.thread = std::thread([&m] {
    m.http.listen_after_bind();
    m.listen_returned = true;
  });
  // Until the loop runs, stop() would not end it: wait for it (microseconds).
  while (!m.http.is_running() && !m.listen_returned) std::this_thread::yield();
}

LiveServer::~LiveServer() {
  impl_->live->Close();
  impl_->http.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int LiveServer::port() const { return impl_->port; }
const std::string& LiveServer::token() const { return impl_->cfg.token; }

std::string LiveServer::url() const {
  const std::string& h = impl_->cfg.host;
  const std::string host = h.find(':') != std::string::npos ? "[" + h + "]" : h;
  return "http://" + (host == "0.0.0.0" ? std::string("127.0.0.1") : host) + ":" +
         std::to_string(impl_->port) + "/?token=" + impl_->cfg.token;
}

uint64_t LiveServer::frames_encoded() const { return impl_->encoded.load(); }

}  // namespace doac::ui
