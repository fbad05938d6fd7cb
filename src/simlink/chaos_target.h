// The simulated vehicle a chaos flight (simlink/chaos.h) injects its
// vehicle faults into, one per sortie, whatever the link: each fault maps
// to the simulated drone's own means.
//
//   fault          MAVLink (SimAutopilot)            ARSDK (SimAnafi, a Parrot Anafi)
//   link lost      set_transmitting(false)           set_transmitting(false): sends nothing
//   position lost  set_position_valid(false): no     set_position_valid(false): PositionChanged
//                  position messages                 says no GPS fix (500)
//   pilot takeover SimulatePilotTakeover: the RC     SimulatePilotTakeover: the SkyController's
//                  mode switch leaves OFFBOARD       pilot takes its sticks (piloting source)
//   back in        in OFFBOARD / GUIDED again        the piloting source is doac's again
//   control
//   battery        InjectFault at the next Step      InjectFault at the next Step
//
//   std::unique_ptr<ChaosTarget> t = ChaosTargetOf(&sim_anafi);
//   t->SetTransmitting(false);
#ifndef DOAC_SIMLINK_CHAOS_TARGET_H_
#define DOAC_SIMLINK_CHAOS_TARGET_H_

#include <memory>

#include "simlink/sim_anafi.h"
#include "simlink/sim_autopilot.h"

namespace doac {

class ChaosTarget {
 public:
  virtual ~ChaosTarget() = default;
  // The radio: while false the drone sends nothing.
  virtual void SetTransmitting(bool on) = 0;
  // GPS / EKF position: while false the drone reports none.
  virtual void SetPositionValid(bool on) = 0;
  // The pilot takes the sticks (doac must yield until re-engaged).
  virtual void PilotTakeover() = 0;
  // doac flies the drone (after a re-engage: control given back).
  virtual bool InControl() const = 0;
  // The battery's charge (0..1), set at the next world step.
  virtual void SetBattery(double frac) = 0;
};

// The drone must outlive the target.
std::unique_ptr<ChaosTarget> ChaosTargetOf(SimAutopilot* autopilot);
std::unique_ptr<ChaosTarget> ChaosTargetOf(SimAnafi* anafi);

}  // namespace doac

#endif  // DOAC_SIMLINK_CHAOS_TARGET_H_
