#include "ui/http_head.h"

#include <cctype>

namespace doac::ui {

namespace {

bool SameName(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// RFC 9110 token characters (field names, methods).
bool TokenChar(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  if (std::isalnum(u)) return true;
  switch (c) {
    case '!':
    case '#':
    case '$':
    case '%':
    case '&':
    case '\'':
    case '*':
    case '+':
    case '-':
    case '.':
    case '^':
    case '_':
    case '`':
    case '|':
    case '~':
      return true;
    default:
      return false;
  }
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string PercentDecode(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && HexDigit(s[i + 1]) >= 0 && HexDigit(s[i + 2]) >= 0) {
      out += static_cast<char>(HexDigit(s[i + 1]) * 16 + HexDigit(s[i + 2]));
      i += 2;
    } else {
      out += s[i] == '+' ? ' ' : s[i];
    }
  }
  return out;
}

bool ParseRequestLine(std::string_view line, HttpHead* head) {
  const size_t sp1 = line.find(' ');
  if (sp1 == std::string_view::npos || sp1 == 0) return false;
  const size_t sp2 = line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos) {
    return false;
  }
  const std::string_view method = line.substr(0, sp1);
  const std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string_view version = line.substr(sp2 + 1);
  for (char c : method) {
    if (!TokenChar(c)) return false;
  }
  if (target.empty() || target.front() != '/') return false;
  for (char c : target) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u == 0x7f) return false;
  }
  if (version != "HTTP/1.1" && version != "HTTP/1.0") return false;
  head->method = std::string(method);
  const size_t q = target.find('?');
  head->path = std::string(target.substr(0, q));
  head->query = q == std::string_view::npos ? "" : std::string(target.substr(q + 1));
  head->version = std::string(version);
  return true;
}

bool ParseField(std::string_view line, HttpHead* head) {
  const size_t colon = line.find(':');
  if (colon == std::string_view::npos || colon == 0) return false;
  const std::string_view name = line.substr(0, colon);
  for (char c : name) {
    if (!TokenChar(c)) return false;  // also refuses obsolete line folding
  }
  const std::string_view value = Trim(line.substr(colon + 1));
  for (char c : value) {
    const unsigned char u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t') || u == 0x7f) return false;
  }
  head->fields.emplace_back(std::string(name), std::string(value));
  return true;
}

}  // namespace

std::string HttpHead::Field(std::string_view name) const {
  for (const auto& [n, v] : fields) {
    if (SameName(n, name)) return v;
  }
  return "";
}

std::string HttpHead::QueryParam(std::string_view name) const {
  std::string_view q = query;
  while (!q.empty()) {
    const size_t amp = q.find('&');
    const std::string_view pair = q.substr(0, amp);
    const size_t eq = pair.find('=');
    if (PercentDecode(pair.substr(0, eq)) == name) {
      return eq == std::string_view::npos ? "" : PercentDecode(pair.substr(eq + 1));
    }
    if (amp == std::string_view::npos) break;
    q.remove_prefix(amp + 1);
  }
  return "";
}

bool HttpHead::WantsClose() const {
  const std::string c = Field("Connection");
  if (SameName(c, "close")) return true;
  return version == "HTTP/1.0" && !SameName(c, "keep-alive");
}

HeadStatus ParseHttpHead(std::string_view bytes, size_t max_bytes, HttpHead* head,
                         size_t* head_bytes) {
  // Find the end of the head: an empty line, CRLF or LF.
  size_t pos = 0;
  size_t end = std::string_view::npos;
  while (pos < bytes.size()) {
    const size_t nl = bytes.find('\n', pos);
    if (nl == std::string_view::npos) break;
    const size_t len = nl - pos - (nl > pos && bytes[nl - 1] == '\r' ? 1 : 0);
    if (len == 0) {
      end = nl + 1;
      break;
    }
    pos = nl + 1;
  }
  if (end == std::string_view::npos) {
    return bytes.size() > max_bytes ? HeadStatus::kTooLarge : HeadStatus::kIncomplete;
  }
  if (end > max_bytes) return HeadStatus::kTooLarge;
  *head = HttpHead{};
  pos = 0;
  bool first = true;
  while (pos < end) {
    const size_t nl = bytes.find('\n', pos);
    std::string_view line = bytes.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl + 1;
    if (line.empty()) {
      if (first) return HeadStatus::kBad;  // no request line
      break;
    }
    if (line.find('\r') != std::string_view::npos || line.find('\0') != std::string_view::npos) {
      return HeadStatus::kBad;
    }
    if (first ? !ParseRequestLine(line, head) : !ParseField(line, head)) return HeadStatus::kBad;
    first = false;
  }
  *head_bytes = end;
  return HeadStatus::kComplete;
}

}  // namespace doac::ui
