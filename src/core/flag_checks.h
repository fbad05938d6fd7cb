// Range checks for numeric command-line flags, shared by every subcommand.
// Unlike CLI::Range, NaN and infinities are refused, and the message names
// the flag and the allowed interval:
//
//   sub->add_option("--max-seconds", o.max_seconds, "...")->check(Within(0, 1e7));
//   $ doac fly ... --max-seconds -1
//   --max-seconds: -1 is outside [0, 10000000]
#ifndef DOAC_CORE_FLAG_CHECKS_H_
#define DOAC_CORE_FLAG_CHECKS_H_

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

namespace doac {

// A flag value that is a finite number in [lo, hi].
inline CLI::Validator Within(double lo, double hi) {
  std::ostringstream range;
  range << "[" << lo << ", " << hi << "]";
  const std::string r = range.str();
  return CLI::Validator(
      [lo, hi, r](std::string& input) -> std::string {
        const char* s = input.c_str();
        char* end = nullptr;
        const double v = std::strtod(s, &end);
        if (end == s || *end != '\0') return input + " is not a number";
        if (!std::isfinite(v) || v < lo || v > hi) return input + " is outside " + r;
        return "";
      },
      "in " + r);
}

}  // namespace doac

#endif  // DOAC_CORE_FLAG_CHECKS_H_
