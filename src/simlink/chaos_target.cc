#include "simlink/chaos_target.h"

namespace doac {
namespace {

class AutopilotTarget : public ChaosTarget {
 public:
  explicit AutopilotTarget(SimAutopilot* ap) : ap_(ap) {}
  void SetTransmitting(bool on) override { ap_->set_transmitting(on); }
  void SetPositionValid(bool on) override { ap_->set_position_valid(on); }
  void PilotTakeover() override { ap_->SimulatePilotTakeover(); }
  bool InControl() const override { return ap_->in_control_mode(); }
  void SetBattery(double frac) override {
    ap_->InjectFault([frac](sim::World* w) { w->mutable_drone().battery = frac; });
  }

 private:
  SimAutopilot* ap_;
};

class AnafiTarget : public ChaosTarget {
 public:
  explicit AnafiTarget(SimAnafi* anafi) : anafi_(anafi) {}
  void SetTransmitting(bool on) override { anafi_->set_transmitting(on); }
  void SetPositionValid(bool on) override { anafi_->set_position_valid(on); }
  void PilotTakeover() override { anafi_->SimulatePilotTakeover(); }
  bool InControl() const override {
    return anafi_->piloting_source() == arsdk::kPilotingController;
  }
  void SetBattery(double frac) override {
    anafi_->InjectFault([frac](sim::World* w) { w->mutable_drone().battery = frac; });
  }

 private:
  SimAnafi* anafi_;
};

}  // namespace

std::unique_ptr<ChaosTarget> ChaosTargetOf(SimAutopilot* autopilot) {
  return std::make_unique<AutopilotTarget>(autopilot);
}

std::unique_ptr<ChaosTarget> ChaosTargetOf(SimAnafi* anafi) {
  return std::make_unique<AnafiTarget>(anafi);
}

}  // namespace doac
