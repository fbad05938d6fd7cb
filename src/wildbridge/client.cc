#include "wildbridge/client.h"

#include "core/error.h"
#include "wildbridge/http.h"
#include "wildbridge/net.h"

namespace doac::wildbridge {

const char* CommandResult::CodeName() const {
  switch (code) {
    case kDispatched:
      return "dispatched";
    case kRejected:
      return "rejected";
    case kInvalid:
      return "invalid";
    case kError:
      return "error";
    case kNotFound:
      return "not_found";
    case kNoAnswer:
      return "no_answer";
  }
  return "?";
}

Client::Client(const ClientConfig& cfg) : cfg_(cfg), routes_(RoutesFor(AppBuild::kMay2026)) {}

void Client::UseBuild(AppBuild build) { routes_ = RoutesFor(build); }

CommandResult Client::Post(const std::string& route, const std::string& body) const {
  CommandResult r;
  if (route.empty()) {
    r.code = CommandResult::kNotFound;
    r.text = "this WildBridge build has no such route";
    return r;
  }
  std::vector<std::pair<std::string, std::string>> fields;
  if (!cfg_.safety_token.empty()) fields.emplace_back("X-Safety-Token", cfg_.safety_token);
  const HttpResult h =
      HttpRequest(cfg_.host, cfg_.http_port, "POST", route, body, fields, cfg_.timeout_s);
  r.seconds = h.seconds;
  if (!h.ok()) {
    r.code = CommandResult::kNoAnswer;
    r.text = h.error;
    return r;
  }
  r.text = h.reply.body;
  switch (ClassifyReply(h.reply.body)) {
    case ReplyKind::kDispatched:
      r.code = CommandResult::kDispatched;
      break;
    case ReplyKind::kRejected:
      r.code = CommandResult::kRejected;
      break;
    case ReplyKind::kInvalid:
      r.code = CommandResult::kInvalid;
      break;
    case ReplyKind::kError:
      r.code = CommandResult::kError;
      break;
    case ReplyKind::kNotFound:
      r.code = CommandResult::kNotFound;
      break;
  }
  return r;
}

int Client::ManualOverride() const {
  const CommandResult r = Post(routes_.manual_override);
  if (r.code != CommandResult::kDispatched) return -1;
  if (r.text == "true") return 1;
  if (r.text == "false") return 0;
  return -1;
}

AppInfo Client::Probe() {
  const std::string where = "wildbridge " + cfg_.host + ":" + std::to_string(cfg_.http_port);
  const HttpResult h =
      HttpRequest(cfg_.host, cfg_.http_port, "GET", "/config", "", {}, cfg_.timeout_s);
  if (!h.ok()) throw Error(h.error);
  const Json j = Json::parse(h.reply.body, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("droneName") || !j.contains("httpPort")) {
    std::string head = h.reply.body.substr(0, 60);
    for (char& c : head) {
      if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    }
    throw Error(where + ": not a WildBridge app (GET /config answered \"" + head + "\")");
  }
  AppInfo info;
  info.config = j;
  if (j["droneName"].is_string()) info.drone_name = j["droneName"].get<std::string>();
  if (j.contains("telemetryPort") && j["telemetryPort"].is_number_integer()) {
    info.telemetry_port = j["telemetryPort"].get<int>();
  }
  routes_ = RoutesFor(AppBuild::kMay2026);
  const CommandResult mo = Post(routes_.manual_override);
  if (mo.code == CommandResult::kNoAnswer) throw Error(where + ": version probe: " + mo.text);
  if (mo.code == CommandResult::kNotFound) {
    info.build = AppBuild::kJan2026;
  } else {
    // Without a token this only ever answers REJECTED (safety build) or Not Found.
    Client bare(*this);
    bare.cfg_.safety_token.clear();
    const CommandResult rel = bare.Post("/releaseSafetyControl");
    if (rel.code == CommandResult::kNoAnswer) throw Error(where + ": version probe: " + rel.text);
    info.build = rel.code == CommandResult::kNotFound ? AppBuild::kMay2026 : AppBuild::kSafety;
  }
  routes_ = RoutesFor(info.build);
  return info;
}

TelemetryLink::TelemetryLink(const TelemetryLinkConfig& cfg, std::function<double()> clock,
                             std::function<void()> on_line)
    : cfg_(cfg),
      clock_(clock ? std::move(clock) : std::function<double()>(Monotonic)),
      on_line_(std::move(on_line)) {
  thread_ = std::thread([this] { Loop(); });
}

TelemetryLink::~TelemetryLink() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

TelemetrySample TelemetryLink::Newest() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sample_;
}

TelemetryStats TelemetryLink::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

std::string TelemetryLink::last_error() const {
  std::lock_guard<std::mutex> lock(mu_);
  return error_;
}

void TelemetryLink::HandleLine(std::string_view line) {
  TelemetryRecord rec;
  std::string err;
  const bool ok = ParseTelemetryLine(line, &rec, &err);
  std::lock_guard<std::mutex> lock(mu_);
  ++stats_.lines;
  const std::string where = "telemetry " + cfg_.host + ":" + std::to_string(cfg_.port);
  if (!ok) {
    ++stats_.bad;
    if (error_.empty()) {
      error_ = where + ": line " + std::to_string(stats_.lines) + " refused: " + err;
    }
    return;
  }
  if (rec.empty) {
    ++stats_.empty;
    return;
  }
  const double now = clock_();
  sample_.valid = true;
  sample_.line_s = now;
  if (line == last_line_) {
    ++stats_.duplicates;
    return;
  }
  ++stats_.distinct;
  last_line_.assign(line);
  sample_.rec = std::move(rec);
  sample_.changed_s = now;
}

void TelemetryLink::Loop() {
  std::vector<char> buf(64 * 1024);
  while (!stop_) {
    Fd fd;
    try {
      fd = ConnectTcp(cfg_.host, cfg_.port, cfg_.connect_timeout_s);
    } catch (const Error&) {
      const double until = Monotonic() + cfg_.reconnect_s;
      while (!stop_ && Monotonic() < until) WaitReadable(-1, 20);
      continue;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.connects;
      sample_.connected = true;
    }
    LineSplitter split(cfg_.max_line_bytes);
    while (!stop_) {
      if (!WaitReadable(fd.get(), 50)) continue;
      const long n = ReadSome(fd.get(), buf.data(), buf.size(), Monotonic() + 0.05);
      if (n <= 0) break;  // EOF or error: reconnect
      split.Feed(
          buf.data(), static_cast<size_t>(n),
          [this](std::string_view line) {
            HandleLine(line);
            if (on_line_) on_line_();
          },
          [this] {
            std::lock_guard<std::mutex> lock(mu_);
            ++stats_.too_long;
            ++stats_.lines;
            const std::string e = "telemetry " + cfg_.host + ":" + std::to_string(cfg_.port) +
                                  ": line over " + std::to_string(cfg_.max_line_bytes) +
                                  " bytes refused";
            if (error_.empty()) error_ = e;
          });
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      sample_.connected = false;
    }
    const double until = Monotonic() + cfg_.reconnect_s;
    while (!stop_ && Monotonic() < until) WaitReadable(-1, 20);
  }
}

}  // namespace doac::wildbridge
