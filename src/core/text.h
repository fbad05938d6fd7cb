// Is this text? For files that users list things in (batch manifests), so
// that a binary file given by mistake is refused naming its line, instead of
// its bytes being printed as a path.
//
//   NotTextReason("clips/a.mp4")  -> ""
//   NotTextReason("\x7f" "ELF\x02") -> "control character 0x7f at column 1"
#ifndef DOAC_CORE_TEXT_H_
#define DOAC_CORE_TEXT_H_

#include <string>
#include <string_view>

namespace doac {

// "" when `line` (one line, without its '\n') is UTF-8 text: no NUL byte, no
// control character but tab (and a '\r' at the end, from CRLF files), no
// malformed, overlong or surrogate UTF-8 sequence. Otherwise what is wrong
// and where ("NUL byte at column 3", "invalid UTF-8 at column 7", "control
// character 0x1b at column 1"); columns count bytes from 1.
std::string NotTextReason(std::string_view line);

// The offset of the first byte of `s` that does not start a well-formed
// UTF-8 sequence (the same rules), or std::string_view::npos when all of it
// is UTF-8. Control characters are not checked here. For whole texts (a
// configuration) whose strings end up in JSON, where a bad byte would throw
// far from where it entered.
size_t InvalidUtf8At(std::string_view s);

// `v` with `digits` digits after the point ("%.*f"), whatever its size:
// Fixed(2.5, 2) -> "2.50", Fixed(1e300, 1) -> all 302 characters.
std::string Fixed(double v, int digits);

// One number through a printf format for a double ("%.1f", "%+.2f %%"), cut
// at 63 characters: for report tables.
std::string FormatNumber(const char* fmt, double v);

}  // namespace doac

#endif  // DOAC_CORE_TEXT_H_
