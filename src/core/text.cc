#include "core/text.h"

#include <cstdint>
#include <cstdio>

namespace doac {

namespace {

// The length of the well-formed UTF-8 sequence at s[i] (a non-ASCII lead
// byte), or 0: its length from the lead byte, and the range of its second
// byte (no overlong forms, no surrogates, nothing past U+10FFFF).
size_t Utf8Length(std::string_view s, size_t i) {
  const uint8_t c = static_cast<uint8_t>(s[i]);
  size_t len = 0;
  uint8_t lo = 0x80, hi = 0xbf;
  if (c >= 0xc2 && c <= 0xdf) {
    len = 2;
  } else if (c >= 0xe0 && c <= 0xef) {
    len = 3;
    if (c == 0xe0) lo = 0xa0;
    if (c == 0xed) hi = 0x9f;
  } else if (c >= 0xf0 && c <= 0xf4) {
    len = 4;
    if (c == 0xf0) lo = 0x90;
    if (c == 0xf4) hi = 0x8f;
  }
  if (len == 0 || i + len > s.size()) return 0;
  for (size_t k = 1; k < len; ++k) {
    const uint8_t b = static_cast<uint8_t>(s[i + k]);
    if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xbf)) return 0;
  }
  return len;
}

}  // namespace

size_t InvalidUtf8At(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    if (static_cast<uint8_t>(s[i]) < 0x80) {
      ++i;
      continue;
    }
    const size_t len = Utf8Length(s, i);
    if (len == 0) return i;
    i += len;
  }
  return std::string_view::npos;
}

std::string NotTextReason(std::string_view line) {
  const size_t n = line.size();
  for (size_t i = 0; i < n;) {
    const uint8_t c = static_cast<uint8_t>(line[i]);
    const std::string at = " at column " + std::to_string(i + 1);
    if (c == 0) return "NUL byte" + at;
    if (c < 0x20 || c == 0x7f) {
      if (c == '\t' || (c == '\r' && i + 1 == n)) {
        ++i;
        continue;
      }
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      return std::string("control character ") + hex + at;
    }
    if (c < 0x80) {
      ++i;
      continue;
    }
    const size_t len = Utf8Length(line, i);
    if (len == 0) return "invalid UTF-8" + at;
    i += len;
  }
  return "";
}

std::string Fixed(double v, int digits) {
  const int n = std::snprintf(nullptr, 0, "%.*f", digits, v);
  if (n <= 0) return std::string();
  std::string out(static_cast<size_t>(n) + 1, '\0');
  std::snprintf(out.data(), out.size(), "%.*f", digits, v);
  out.resize(static_cast<size_t>(n));
  return out;
}

std::string FormatNumber(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace doac
