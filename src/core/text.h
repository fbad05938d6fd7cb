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

}  // namespace doac

#endif  // DOAC_CORE_TEXT_H_
