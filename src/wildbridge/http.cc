#include "wildbridge/http.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

#include "core/error.h"
#include "wildbridge/net.h"

namespace doac::wildbridge {
namespace {

bool IEquals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

bool IStartsWith(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && IEquals(s.substr(0, prefix.size()), prefix);
}

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return std::string(s.substr(b, e - b));
}

}  // namespace

std::string HttpReply::Field(std::string_view name) const {
  for (const auto& f : fields) {
    if (IEquals(f.first, name)) return f.second;
  }
  return "";
}

int ParseHttpReply(std::string_view bytes, bool at_eof, HttpReply* reply, std::string* err) {
  // The head ends at the first empty line (LF LF or CRLF CRLF, mixed allowed).
  size_t pos = 0;
  std::vector<std::string_view> lines;
  size_t head_end = std::string_view::npos;
  while (pos < bytes.size()) {
    const size_t nl = bytes.find('\n', pos);
    if (nl == std::string_view::npos) break;
    std::string_view line = bytes.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl + 1;
    if (line.empty()) {
      if (lines.empty()) continue;  // tolerate a stray blank line before the status
      head_end = pos;
      break;
    }
    lines.push_back(line);
  }
  if (head_end == std::string_view::npos) {
    if (bytes.size() > kMaxReplyBytes) {
      *err = "reply head larger than " + std::to_string(kMaxReplyBytes) + " bytes";
      return -1;
    }
    if (at_eof) {
      *err = bytes.empty() ? "the connection closed without a reply"
                           : "not an HTTP reply (no end of head before the connection closed)";
      return -1;
    }
    // A first line already there that is not a status line: refuse early.
    if (!lines.empty() && lines[0].rfind("HTTP/", 0) != 0) {
      *err = "not an HTTP reply: \"" + std::string(lines[0].substr(0, 60)) + "\"";
      return -1;
    }
    return 0;
  }
  const std::string_view status = lines[0];
  if (status.rfind("HTTP/1.", 0) != 0 || status.size() < 12 || status[8] != ' ' ||
      !std::isdigit(static_cast<unsigned char>(status[9])) ||
      !std::isdigit(static_cast<unsigned char>(status[10])) ||
      !std::isdigit(static_cast<unsigned char>(status[11]))) {
    *err = "not an HTTP reply: \"" + std::string(status.substr(0, 60)) + "\"";
    return -1;
  }
  HttpReply r;
  r.status = std::atoi(std::string(status.substr(9, 3)).c_str());
  for (size_t i = 1; i < lines.size(); ++i) {
    const size_t colon = lines[i].find(':');
    if (colon == std::string_view::npos || colon == 0) {
      *err = "malformed header line: \"" + std::string(lines[i].substr(0, 60)) + "\"";
      return -1;
    }
    r.fields.emplace_back(Trim(lines[i].substr(0, colon)), Trim(lines[i].substr(colon + 1)));
  }
  const std::string cl = r.Field("Content-Length");
  const std::string_view rest = bytes.substr(head_end);
  if (!cl.empty()) {
    char* end = nullptr;
    const long long n = std::strtoll(cl.c_str(), &end, 10);
    if (*end != '\0' || n < 0) {
      *err = "bad Content-Length \"" + cl + "\"";
      return -1;
    }
    if (static_cast<unsigned long long>(n) > kMaxReplyBytes) {
      *err = "reply body of " + cl + " bytes is over the limit";
      return -1;
    }
    if (rest.size() < static_cast<size_t>(n)) {
      if (at_eof) {
        *err = "reply body shorter than its Content-Length";
        return -1;
      }
      return 0;
    }
    r.body = std::string(rest.substr(0, static_cast<size_t>(n)));
  } else {
    if (!at_eof) return 0;  // no length: the body runs to EOF
    r.body = std::string(rest);
  }
  *reply = std::move(r);
  return 1;
}

HttpResult HttpRequest(const std::string& host, int port, const std::string& method,
                       const std::string& path, const std::string& body,
                       const std::vector<std::pair<std::string, std::string>>& fields,
                       double timeout_s) {
  HttpResult res;
  const double t0 = Monotonic(), deadline = t0 + timeout_s;
  Fd fd;
  try {
    fd = ConnectTcp(host, port, timeout_s);
  } catch (const Error& e) {
    res.code = HttpResult::kNoConnect;
    res.error = e.what();
    res.seconds = Monotonic() - t0;
    return res;
  }
  std::string req =
      method + " " + path + " HTTP/1.1\r\nHost: " + host + ":" + std::to_string(port) + "\r\n";
  for (const auto& f : fields) req += f.first + ": " + f.second + "\r\n";
  if (!body.empty()) req += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  req += "\r\n" + body;
  const std::string where = "wildbridge " + host + ":" + std::to_string(port) + " " + path;
  if (!SendAll(fd.get(), req, deadline)) {
    res.code = HttpResult::kNoReply;
    res.error = where + ": the request could not be sent";
    res.seconds = Monotonic() - t0;
    return res;
  }
  std::string bytes;
  char buf[8192];
  for (;;) {
    const long n = ReadSome(fd.get(), buf, sizeof(buf), deadline);
    const bool eof = n == 0;
    if (n < 0) {
      res.code = HttpResult::kNoReply;
      res.error = where + ": no reply within " + std::to_string(timeout_s).substr(0, 4) + " s";
      break;
    }
    bytes.append(buf, static_cast<size_t>(n));
    std::string err;
    const int p = ParseHttpReply(bytes, eof, &res.reply, &err);
    if (p > 0) break;
    if (p < 0) {
      res.code = eof && bytes.empty() ? HttpResult::kNoReply : HttpResult::kBadReply;
      res.error = where + ": " + err;
      break;
    }
    if (bytes.size() > kMaxReplyBytes + 65536) {
      res.code = HttpResult::kBadReply;
      res.error = where + ": reply larger than " + std::to_string(kMaxReplyBytes) + " bytes";
      break;
    }
  }
  res.seconds = Monotonic() - t0;
  return res;
}

namespace {

// Reads one line (to LF, CR dropped) into *line. False on EOF/error/stop
// or a line over max_line.
bool ReadLine(int fd, const std::atomic<bool>& stop, std::string* pending, std::string* line,
              size_t max_line) {
  for (;;) {
    const size_t nl = pending->find('\n');
    if (nl != std::string::npos) {
      *line = pending->substr(0, nl);
      if (!line->empty() && line->back() == '\r') line->pop_back();
      pending->erase(0, nl + 1);
      return true;
    }
    if (pending->size() > max_line) return false;
    if (stop) return false;
    if (!WaitReadable(fd, 100)) continue;
    char buf[4096];
    const long n = ReadSome(fd, buf, sizeof(buf), Monotonic() + 0.1);
    if (n <= 0) return false;
    pending->append(buf, static_cast<size_t>(n));
  }
}

}  // namespace

AppRead ReadAppRequest(int fd, const std::atomic<bool>& stop, AppRequest* req, size_t max_line) {
  std::string pending, line;
  if (!ReadLine(fd, stop, &pending, &line, max_line)) return AppRead::kClosed;
  // Kotlin split(" "): single spaces, empty parts kept.
  std::vector<std::string> parts;
  size_t b = 0;
  for (;;) {
    const size_t sp = line.find(' ', b);
    parts.push_back(line.substr(b, sp == std::string::npos ? std::string::npos : sp - b));
    if (sp == std::string::npos) break;
    b = sp + 1;
  }
  if (parts.size() < 3) return AppRead::kNoReply;
  AppRequest r;
  r.method = parts[0];
  r.uri = parts[1];
  long content_length = 0;
  for (;;) {
    if (!ReadLine(fd, stop, &pending, &line, max_line)) return AppRead::kClosed;
    if (line.empty()) break;
    if (IStartsWith(line, "Content-Length:")) {
      const std::string v = Trim(line.substr(15));
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      content_length = (!v.empty() && *end == '\0' && n > 0) ? n : 0;  // toIntOrNull ?: 0
    } else if (IStartsWith(line, "X-Safety-Token:")) {
      r.has_token = true;
      r.token = Trim(line.substr(15));
    }
  }
  if (r.method == "POST" && content_length > 0) {
    // One read of at most n characters: what has arrived so far, or one
    // more segment.
    if (pending.empty() && WaitReadable(fd, 1000)) {
      char buf[8192];
      const long n =
          ReadSome(fd, buf, std::min<size_t>(sizeof(buf), content_length), Monotonic() + 0.1);
      if (n > 0) pending.assign(buf, static_cast<size_t>(n));
    }
    r.body = pending.substr(0, static_cast<size_t>(content_length));
  }
  *req = std::move(r);
  return AppRead::kRequest;
}

std::string AppReply(const std::string& body) {
  return "HTTP/1.1 200 OK\nContent-Type: text/plain\nContent-Length: " +
         std::to_string(body.size()) +
         "\nAccess-Control-Allow-Origin: *\nAccess-Control-Allow-Methods: GET, POST, "
         "OPTIONS\nAccess-Control-Allow-Headers: Content-Type\n\n" +
         body;
}

}  // namespace doac::wildbridge
