#include "wildbridge/sticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace doac::wildbridge {
namespace {

constexpr double kDeg = M_PI / 180.0;

double Axis(double v, double full, double limit, bool* sat) {
  double s = full > 0 ? v / full : 0;
  if (!std::isfinite(s)) s = 0;
  if (std::abs(s) > limit) {
    *sat = true;
    s = std::copysign(limit, s);
  }
  return s;
}

}  // namespace

std::string Sticks::Body() const {
  char b[96];
  std::snprintf(b, sizeof(b), "%.4f,%.4f,%.4f,%.4f", left_x, left_y, right_x, right_y);
  return b;
}

Sticks SticksFromCommand(const Command& cmd, const StickScale& scale, bool* saturated) {
  bool sat = false;
  const double lim = std::clamp(scale.limit, 0.0, 1.0);
  Sticks s;
  s.left_x = Axis(cmd.yaw_rate, scale.yaw_rate_dps * kDeg, lim, &sat);
  s.left_y = Axis(-cmd.vertical, scale.vertical_mps, lim, &sat);  // doac: +down; stick: +up
  s.right_x = Axis(cmd.lateral, scale.horizontal_mps, lim, &sat);
  s.right_y = Axis(cmd.forward, scale.horizontal_mps, lim, &sat);
  // "%.4f" on the wire: what rounds to zero is zero.
  for (double* v : {&s.left_x, &s.left_y, &s.right_x, &s.right_y}) {
    if (std::abs(*v) < 5e-5) *v = 0;
  }
  if (saturated) *saturated = sat;
  return s;
}

Command CommandFromSticks(const Sticks& s, const StickScale& scale) {
  auto c = [](double v) { return std::clamp(std::isfinite(v) ? v : 0.0, -1.0, 1.0); };
  Command cmd;
  cmd.yaw_rate = static_cast<float>(c(s.left_x) * scale.yaw_rate_dps * kDeg);
  cmd.vertical = static_cast<float>(-c(s.left_y) * scale.vertical_mps);
  cmd.lateral = static_cast<float>(c(s.right_x) * scale.horizontal_mps);
  cmd.forward = static_cast<float>(c(s.right_y) * scale.horizontal_mps);
  return cmd;
}

bool ParseStickBody(const std::string& body, Sticks* s, std::string* err) {
  std::vector<std::string> parts;
  size_t b = 0;
  for (;;) {
    const size_t c = body.find(',', b);
    parts.push_back(body.substr(b, c == std::string::npos ? std::string::npos : c - b));
    if (c == std::string::npos) break;
    b = c + 1;
  }
  if (parts.size() < 4) {
    *err = "Index " + std::to_string(parts.size()) + " out of bounds for length " +
           std::to_string(parts.size());
    return false;
  }
  double v[4];
  for (int i = 0; i < 4; ++i) {
    std::string p = parts[static_cast<size_t>(i)];
    // Kotlin toFloat trims nothing but accepts a leading '+', decimals and exponents.
    char* end = nullptr;
    v[i] = p.empty() ? 0 : std::strtod(p.c_str(), &end);
    if (p.empty() || *end != '\0' || p.find_first_of("xXpP") != std::string::npos) {
      *err = "For input string: \"" + p + "\"";
      return false;
    }
  }
  s->left_x = v[0], s->left_y = v[1], s->right_x = v[2], s->right_y = v[3];
  return true;
}

}  // namespace doac::wildbridge
