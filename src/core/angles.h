// Angle helpers shared by every part: radians per degree, and an angle
// wrapped to [-pi, pi].
#ifndef DOAC_CORE_ANGLES_H_
#define DOAC_CORE_ANGLES_H_

#include <cmath>

namespace doac {

constexpr double kDeg = M_PI / 180.0;  // radians per degree: 30 * kDeg is 30 degrees

// `a` (radians) moved by whole turns into [-pi, pi].
inline double WrapAngle(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace doac

#endif  // DOAC_CORE_ANGLES_H_
