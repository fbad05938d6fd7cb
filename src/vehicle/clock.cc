#include "core/clock.h"

#include "vehicle/vehicle.h"

namespace doac {

double MonotonicSeconds() { return RealClock::Default()->Now(); }

}  // namespace doac
