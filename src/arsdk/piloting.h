// Body-frame velocity and yaw rate <-> ARSDK PCMD percentages.
//
// A PCMD does not carry velocities: roll and pitch are percentages of the
// drone's max tilt setting, gaz a percentage of its max vertical speed and
// yaw a percentage of its max rotation speed (ardrone3.xml, PCMD). doac's
// setpoints are velocities, so the mapping needs the drone's own reported
// settings (PilotingLimits, from MaxTiltChanged / MaxVerticalSpeedChanged /
// MaxRotationSpeedChanged) and a model of how tilt becomes speed. In steady
// flight with linear drag c (1/s), thrust tilted by angle a balances drag at
//
//     v = g * tan(a) / c,
//
// so the tilt for speed v is atan(c * v / g). The simulated Anafi uses the
// inverse with the same constant, so a velocity survives the round trip up
// to the 1 % resolution of PCMD.
#ifndef DOAC_ARSDK_PILOTING_H_
#define DOAC_ARSDK_PILOTING_H_

#include "arsdk/messages.h"
#include "core/types.h"

namespace doac::arsdk {

struct PilotingLimits {
  double max_tilt_deg = 20;       // MaxTiltChanged.current
  double max_vertical_mps = 1.0;  // MaxVerticalSpeedChanged.current
  double max_rotation_dps = 60;   // MaxRotationSpeedChanged.current
  bool Valid() const { return max_tilt_deg > 0 && max_vertical_mps > 0 && max_rotation_dps > 0; }
};

// Linear drag of the airframe, 1/s. 0.45 puts an Anafi at its published
// ~15 m/s top speed at 35 degrees of tilt; configurable per drone.
constexpr double kDefaultDragPerS = 0.45;

// The PCMD that flies `c` (forward +x, lateral +y right, vertical +down,
// yaw_rate clockwise, SI units). Percentages are rounded and clamped to
// [-100, 100]; `saturated`, when given, says whether any axis was clamped.
// flag is 1 when roll or pitch is non-zero. timestamp_and_seq is left 0.
Pcmd PcmdFromCommand(const Command& c, const PilotingLimits& lim, double drag_per_s,
                     bool* saturated = nullptr);

// The velocity command a drone with these limits flies for `p`. Roll and
// pitch count only when flag is 1.
Command CommandFromPcmd(const Pcmd& p, const PilotingLimits& lim, double drag_per_s);

}  // namespace doac::arsdk

#endif  // DOAC_ARSDK_PILOTING_H_
