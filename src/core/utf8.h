// UTF-8 validity, for text that comes from outside (configs, manifests):
// strings doac carries into JSON must be valid UTF-8, or serializing them
// later throws far from where they entered.
#ifndef DOAC_CORE_UTF8_H_
#define DOAC_CORE_UTF8_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace doac {

// The offset of the first byte that does not start or continue a valid
// UTF-8 sequence (overlong forms, surrogates and values above U+10FFFF are
// invalid), or std::string_view::npos when all of `s` is valid.
size_t InvalidUtf8At(std::string_view s);

// "line L" (from 1) of offset `at` in `s`, for error messages.
std::string LineOf(std::string_view s, size_t at);

}  // namespace doac

#endif  // DOAC_CORE_UTF8_H_
