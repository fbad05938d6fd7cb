// A Parrot Anafi (or any ARSDK "ardrone3" drone) over Wi-Fi, behind the same
// Vehicle contract as MAVLink. doac speaks the protocol itself (src/arsdk/):
// no Olympe, no Parrot libraries.
//
// Conventions followed:
// - Connection: the TCP JSON handshake on the discovery port (44444), then
//   UDP: our d2c port receives, the drone's c2d port takes commands. At once
//   doac asks for all settings and states (common AllSettings / AllStates).
// - Setpoints: PCMD streamed at `pcmd_hz` (ARSDK's own controllers: 20 Hz),
//   mapped from body-frame velocity + yaw rate to percentages through the
//   max tilt, max vertical speed and max rotation speed the drone reports
//   (arsdk/piloting.h). No PCMD goes out non-zero before those are known.
// - Failsafe: the streamed PCMD is zero (flag 0: hold position) whenever the
//   caller's setpoint is older than `setpoint_timeout_s`, the link is silent
//   for `link_timeout_s`, the drone is not hovering or flying, a
//   SkyController's sticks have it (below), after
//   StopOffboard(), Land() or ReturnToLaunch() (until StartOffboard()), and
//   when this object is destroyed.
// - Telemetry from events: PositionChanged (GPS), AltitudeChanged (above
//   take-off), SpeedChanged (NED), AttitudeChanged (heading), battery,
//   gimbal attitude. Local NED is GPS relative to the drone's home
//   (HomeChanged, sent with the settings); none until the home is known,
//   and none while PositionChanged says there is no fix (500).
// - Pilot takeover, through a SkyController: its pilotingSource event
//   (skyctrl.CoPilotingState) names who pilots. While it is the
//   SkyController's own sticks doac is not in control (GetStatus), so the
//   supervisor yields. Engage() asks for the source (setPilotingSource
//   Controller) unless it is known to be doac's, and when the sticks have
//   it waits until the SkyController grants it. Without a SkyController
//   (direct Wi-Fi) the drone ignores the request, no event comes and
//   nothing else changes.
// - Take-off / landing / return: TakeOff, Landing, NavigateHome on the
//   acknowledged buffer, supervised through FlyingStateChanged.
// - Camera: camera.take_photo (main camera).
#ifndef DOAC_VEHICLE_ANAFI_VEHICLE_H_
#define DOAC_VEHICLE_ANAFI_VEHICLE_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "arsdk/endpoint.h"
#include "arsdk/net.h"
#include "arsdk/piloting.h"
#include "vehicle/vehicle.h"

namespace doac {

// Section "vehicle.anafi" of the configuration.
struct AnafiVehicleConfig {
  std::string controller_name = "doac";
  int d2c_port = 0;                 // our UDP receive port; 0: any free one
  double pcmd_hz = 20;              // 10..50
  double setpoint_timeout_s = 0.5;  // older setpoints become a hover
  double link_timeout_s = 1.5;      // default: safety.heartbeat_timeout_s
  double connect_timeout_s = 5;     // discovery, and waiting for the settings
  double takeoff_timeout_s = 30;    // TakeOff until hovering at the requested height
  double command_timeout_s = 3;     // Landing / NavigateHome until the drone reports it
  double drag_per_s = arsdk::kDefaultDragPerS;
  // Settings applied at connection when > 0 (else the drone's own are used).
  double max_tilt_deg = 0;
  double max_vertical_speed_mps = 0;
  double max_rotation_speed_dps = 0;
  // Camera pitch reported until the drone's gimbal attitude arrives.
  double gimbal_pitch_deg = -90;
  arsdk::EndpointConfig link;
};
AnafiVehicleConfig AnafiVehicleFromConfig(const Json& config);  // throws doac::Error

class AnafiVehicle : public Vehicle {
 public:
  // Runs the discovery handshake with host:discovery_port (throws doac::Error
  // when the drone does not answer or refuses) and starts the link. `clock`
  // (seconds) times link freshness and setpoints, as for MavlinkVehicle.
  AnafiVehicle(const std::string& host, int discovery_port, const AnafiVehicleConfig& cfg,
               std::function<double()> clock = {});
  ~AnafiVehicle() override;

  Telemetry GetTelemetry() override;
  VehicleStatus GetStatus() override;
  void SendVelocity(const Command& cmd) override;
  void TriggerCamera() override;
  VehicleResult StartOffboard() override;
  VehicleResult StopOffboard() override;
  // Waits for the link and the piloting limits; the drone must be landed,
  // taking off or airborne (not landing, not in emergency). Through a
  // SkyController whose sticks have the drone, asks for the piloting
  // source and fails (denied) when it is not granted within
  // command_timeout_s.
  VehicleResult Engage() override;
  // From the ground: TakeOff, until the drone hovers (about a metre up);
  // RunTakeoff climbs the rest with PCMD through the safety layer.
  VehicleResult BeginClimb(double alt_m) override;
  VehicleResult HoldPosition() override;  // zero PCMD (flag 0): the drone holds
  VehicleResult Land() override;
  VehicleResult ReturnToLaunch() override;
  double Now() override { return clock_(); }

  // Waits until the link is up, the piloting limits are known and the
  // drone has sent all its states (AllStatesChanged).
  bool WaitConnected(double timeout_s);
  arsdk::PilotingLimits limits() const;
  int32_t flying_state() const;
  // arsdk::PilotingSourceKind as the SkyController last said; -1: none heard
  // (no SkyController in the loop).
  int32_t piloting_source() const;
  uint64_t pcmd_sent() const { return pcmd_sent_; }
  uint64_t pcmd_saturated() const { return pcmd_saturated_; }
  uint64_t photos_saved() const { return photos_saved_; }
  // Datagrams received and handled (a lockstep simulation waits on it).
  uint64_t datagrams_received() const { return datagrams_received_; }
  arsdk::EndpointStats link_stats() const { return endpoint_->stats(); }

 private:
  void RxLoop();
  void TxLoop();
  void Handle(const arsdk::Message& m);
  // The PCMD to stream now; caller holds mu_.
  arsdk::Pcmd PcmdNow(double now);
  void SendPcmd(const arsdk::Pcmd& p);
  bool WaitFor(const std::function<bool()>& pred, double timeout_s);

  AnafiVehicleConfig cfg_;
  std::function<double()> clock_;
  std::unique_ptr<arsdk::UdpSocket> socket_;
  std::unique_ptr<arsdk::Endpoint> endpoint_;
  std::string drone_host_;
  std::atomic<bool> stop_{false};
  std::thread rx_, tx_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  double t0_ = 0;
  double last_rx_ = -1;  // clock_() of the newest datagram
  Telemetry tel_;
  bool have_home_ = false;
  double home_lat_ = 0, home_lon_ = 0;  // the local NED origin
  arsdk::PilotingLimits limits_;
  int limits_known_ = 0;  // bit 0 tilt, 1 vertical, 2 rotation
  bool gimbal_known_ = false;
  int32_t flying_state_ = -1;
  int32_t home_state_ = -1;
  int32_t piloting_source_ = -1;
  bool all_states_ = false;  // AllStatesChanged: the answer to AllStates is complete
  Command cmd_;
  double cmd_time_ = -1e9;
  bool streaming_ = true;  // false after StopOffboard / Land / ReturnToLaunch
  bool stopped_ = false;   // StopOffboard & co: only StartOffboard streams again
  uint8_t pcmd_seq_ = 0;
  std::atomic<uint64_t> pcmd_sent_{0}, pcmd_saturated_{0}, photos_saved_{0};
  std::atomic<uint64_t> datagrams_received_{0};
};

// "anafi:HOST[:PORT]" (PORT: the discovery port, 44444 by default), with
// section vehicle.anafi of `config`. Throws doac::Error for a malformed URL
// or a drone that does not answer.
std::unique_ptr<Vehicle> OpenAnafiVehicle(const std::string& url, const Json& config);

}  // namespace doac

#endif  // DOAC_VEHICLE_ANAFI_VEHICLE_H_
