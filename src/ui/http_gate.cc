#include "ui/http_gate.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <vector>

#include "core/error.h"

namespace doac::ui {

namespace {

using Clock = std::chrono::steady_clock;

const char* StatusText(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 503:
      return "Service Unavailable";
    default:
      return "Status";
  }
}

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string PeerAddress(const sockaddr_storage& a) {
  char buf[INET6_ADDRSTRLEN] = "";
  if (a.ss_family == AF_INET) {
    inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in&>(a).sin_addr, buf, sizeof(buf));
  } else if (a.ss_family == AF_INET6) {
    inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6&>(a).sin6_addr, buf, sizeof(buf));
  }
  return buf;
}

// Sends a short reply and closes: the write side first, so the client reads
// the whole answer before the connection goes.
void ReplyAndClose(int fd, const std::string& reply) {
  size_t sent = 0;
  while (sent < reply.size()) {
    const ssize_t n = send(fd, reply.data() + sent, reply.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // a full send buffer on a reply this small: the client is not reading
    sent += static_cast<size_t>(n);
  }
  shutdown(fd, SHUT_WR);
  char sink[4096];
  while (recv(fd, sink, sizeof(sink), MSG_DONTWAIT) > 0) {
  }
  close(fd);
}

}  // namespace

GateVerdict GateVerdict::Reply(int status, const std::string& content_type,
                               const std::string& body) {
  GateVerdict v;
  v.reply = "HTTP/1.1 " + std::to_string(status) + " " + StatusText(status) +
            "\r\nContent-Type: " + content_type +
            "\r\nContent-Length: " + std::to_string(body.size()) +
            "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n" + body;
  return v;
}

struct HttpGate::Impl {
  HttpGateConfig cfg;
  Classify classify;
  Serve serve;
  int listen_fd = -1;
  int wake_fd = -1;
  int epoll_fd = -1;
  int port = 0;
  std::atomic<bool> stopping{false};
  std::thread gate;

  // Waiting for a head; touched only by the gate's thread.
  struct Waiting {
    std::string buffered;
    std::string peer;
    Clock::time_point deadline;
    uint64_t order = 0;
  };
  std::unordered_map<int, Waiting> waiting;
  uint64_t next_order = 0;

  // Handed back by workers after a kept-alive request.
  std::mutex back_mu;
  std::vector<GateConnection> back;

  // Dispatched requests and the workers that serve them.
  struct Job {
    HttpHead head;
    GateConnection conn;
  };
  std::mutex job_mu;
  std::condition_variable job_cv;
  std::deque<Job> jobs;
  std::vector<std::thread> workers;

  void Bind() {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* found = nullptr;
    const std::string port_text = std::to_string(cfg.port);
    if (getaddrinfo(cfg.host.c_str(), port_text.c_str(), &hints, &found) != 0 || !found) {
      throw Error("cannot resolve " + cfg.host);
    }
    for (addrinfo* a = found; a && listen_fd < 0; a = a->ai_next) {
      const int fd =
          socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
      if (fd < 0) continue;
      // SO_REUSEADDR only: a restarted doac rebinds at once, but a port
      // another process listens on is refused.
      int yes = 1;
      setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
      if (bind(fd, a->ai_addr, a->ai_addrlen) == 0 && listen(fd, 1024) == 0) {
        listen_fd = fd;
      } else {
        close(fd);
      }
    }
    freeaddrinfo(found);
    if (listen_fd < 0) {
      throw Error(cfg.port == 0 ? "cannot bind a port on " + cfg.host
                                : "cannot bind (address in use, or not this machine's?)");
    }
    sockaddr_storage a{};
    socklen_t len = sizeof(a);
    getsockname(listen_fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6&>(a).sin6_port
                                         : reinterpret_cast<sockaddr_in&>(a).sin_port);
  }

  void Watch(int fd) {
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.fd = fd;
    epoll_ctl(epoll_fd, EPOLL_CTL_ADD, fd, &ev);
  }

  void Drop(int fd) {
    epoll_ctl(epoll_fd, EPOLL_CTL_DEL, fd, nullptr);
    waiting.erase(fd);
    close(fd);
  }

  // The oldest waiting connection, of `peer` or (peer empty) of anyone.
  int Oldest(const std::string& peer) const {
    int fd = -1;
    uint64_t order = ~0ull;
    for (const auto& [f, w] : waiting) {
      if ((peer.empty() || w.peer == peer) && w.order < order) order = w.order, fd = f;
    }
    return fd;
  }

  // Makes room for one more waiting connection from `peer`.
  void Admit(const std::string& peer) {
    int same = 0;
    for (const auto& kv : waiting) same += kv.second.peer == peer;
    if (same >= cfg.max_per_client) Drop(Oldest(peer));
    if (static_cast<int>(waiting.size()) >= cfg.max_connections) Drop(Oldest(""));
  }

  void Enter(GateConnection c, double timeout_s) {
    Admit(c.peer);
    const int fd = c.fd;
    Waiting& w = waiting[fd];
    w.buffered = std::move(c.buffered);
    w.peer = std::move(c.peer);
    w.deadline = Clock::now() + Seconds(timeout_s);
    w.order = next_order++;
    Watch(fd);
    TryHead(fd);  // a pipelined request may be buffered already
  }

  void AcceptAll() {
    for (;;) {
      sockaddr_storage a{};
      socklen_t len = sizeof(a);
      const int fd =
          accept4(listen_fd, reinterpret_cast<sockaddr*>(&a), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        // Out of descriptors: the oldest waiting connection makes room (else
        // the listening socket would stay readable and the loop spin).
        if ((errno == EMFILE || errno == ENFILE) && !waiting.empty()) {
          Drop(Oldest(""));
          continue;
        }
        return;  // EAGAIN
      }
      int yes = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof(yes));
      Enter(GateConnection{fd, "", PeerAddress(a)}, cfg.head_timeout_s);
    }
  }

  void OnReadable(int fd) {
    auto it = waiting.find(fd);
    if (it == waiting.end()) return;
    char buf[4096];
    for (;;) {
      const ssize_t n = recv(fd, buf, sizeof(buf), 0);
      if (n > 0) {
        it->second.buffered.append(buf, static_cast<size_t>(n));
        if (it->second.buffered.size() > cfg.max_head_bytes) break;
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
      if (n < 0 && errno == EINTR) continue;
      // The client closed (or the connection failed): a whole head already
      // buffered is still answered (a client may half-close after sending).
      HttpHead head;
      size_t head_bytes = 0;
      if (ParseHttpHead(it->second.buffered, cfg.max_head_bytes, &head, &head_bytes) !=
          HeadStatus::kComplete) {
        Drop(fd);
        return;
      }
      break;
    }
    TryHead(fd);
  }

  void TryHead(int fd) {
    auto it = waiting.find(fd);
    if (it == waiting.end()) return;
    HttpHead head;
    size_t head_bytes = 0;
    const HeadStatus status =
        ParseHttpHead(it->second.buffered, cfg.max_head_bytes, &head, &head_bytes);
    if (status == HeadStatus::kIncomplete) return;
    GateVerdict verdict;
    if (status == HeadStatus::kTooLarge) {
      verdict = GateVerdict::Reply(431, "text/plain", "431 request head too large\n");
    } else if (status == HeadStatus::kBad) {
      verdict = GateVerdict::Reply(400, "text/plain", "400 bad request\n");
    } else {
      try {
        verdict = classify(head, it->second.peer);
      } catch (...) {  // never lose the gate thread: it is what answers Hold
        verdict = GateVerdict::Reply(500, "text/plain", "500 internal error\n");
      }
    }
    GateConnection conn{fd, std::move(it->second.buffered), std::move(it->second.peer)};
    epoll_ctl(epoll_fd, EPOLL_CTL_DEL, fd, nullptr);
    waiting.erase(it);
    if (!verdict.dispatch) {
      ReplyAndClose(fd, verdict.reply);
      return;
    }
    std::unique_lock<std::mutex> lock(job_mu);
    if (static_cast<int>(jobs.size()) >= cfg.max_queued) {
      lock.unlock();
      ReplyAndClose(fd, GateVerdict::Reply(503, "text/plain", "503 busy, try again\n").reply);
      return;
    }
    jobs.push_back(Job{std::move(head), std::move(conn)});
    lock.unlock();
    job_cv.notify_one();
  }

  void Expire() {
    const auto now = Clock::now();
    std::vector<int> late;
    for (const auto& [fd, w] : waiting) {
      if (w.deadline <= now) late.push_back(fd);
    }
    for (int fd : late) Drop(fd);
  }

  int NextTimeoutMs() const {
    auto next = Clock::now() + std::chrono::seconds(1);
    for (const auto& kv : waiting) next = std::min(next, kv.second.deadline);
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count();
    return static_cast<int>(std::max<int64_t>(1, ms + 1));
  }

  void TakeBack() {
    std::vector<GateConnection> got;
    {
      std::lock_guard<std::mutex> lock(back_mu);
      got.swap(back);
    }
    for (GateConnection& c : got) Enter(std::move(c), cfg.keep_alive_s);
  }

  void Loop() {
    epoll_event events[64];
    while (!stopping) {
      const int n = epoll_wait(epoll_fd, events, 64, NextTimeoutMs());
      for (int i = 0; i < n; ++i) {
        const int fd = events[i].data.fd;
        if (fd == listen_fd) {
          AcceptAll();
        } else if (fd == wake_fd) {
          uint64_t count;
          while (read(wake_fd, &count, sizeof(count)) > 0) {
          }
          TakeBack();
        } else {
          OnReadable(fd);
        }
      }
      Expire();
    }
  }

  void Work() {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(job_mu);
        job_cv.wait(lock, [this] { return stopping || !jobs.empty(); });
        if (jobs.empty()) return;  // stopping
        job = std::move(jobs.front());
        jobs.pop_front();
      }
      bool keep = false;
      try {
        keep = serve(job.head, &job.conn);
      } catch (...) {
        keep = false;  // a handler's failure closes its connection, nothing more
      }
      if (!keep || stopping) {
        close(job.conn.fd);
        continue;
      }
      {
        std::lock_guard<std::mutex> lock(back_mu);
        back.push_back(std::move(job.conn));
      }
      const uint64_t one = 1;
      if (write(wake_fd, &one, sizeof(one)) < 0) {
        // the counter cannot overflow here; nothing to do
      }
    }
  }
};

HttpGate::HttpGate(const HttpGateConfig& cfg, Classify classify, Serve serve)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.cfg = cfg;
  m.classify = std::move(classify);
  m.serve = std::move(serve);
  m.Bind();
  m.wake_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  m.epoll_fd = epoll_create1(EPOLL_CLOEXEC);
  if (m.wake_fd < 0 || m.epoll_fd < 0) {
    close(m.listen_fd);
    throw Error(std::string("cannot start the gate: ") + std::strerror(errno));
  }
  m.Watch(m.listen_fd);
  m.Watch(m.wake_fd);
  for (int i = 0; i < std::max(1, cfg.workers); ++i) m.workers.emplace_back([&m] { m.Work(); });
  m.gate = std::thread([&m] { m.Loop(); });
}

HttpGate::~HttpGate() {
  Impl& m = *impl_;
  m.stopping = true;
  const uint64_t one = 1;
  if (write(m.wake_fd, &one, sizeof(one)) < 0) {
    // the gate wakes at its next timeout (at most a second) instead
  }
  m.gate.join();
  m.job_cv.notify_all();
  for (std::thread& t : m.workers) t.join();
  for (const auto& kv : m.waiting) close(kv.first);
  for (const auto& job : m.jobs) close(job.conn.fd);
  for (const auto& c : m.back) close(c.fd);
  close(m.listen_fd);
  close(m.wake_fd);
  close(m.epoll_fd);
}

int HttpGate::port() const { return impl_->port; }
int HttpGate::listen_fd() const { return impl_->listen_fd; }

}  // namespace doac::ui
