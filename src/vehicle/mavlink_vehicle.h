// A real autopilot (PX4 or ArduPilot) over MAVLink v2 / UDP.
//
// Conventions followed:
// - A GCS heartbeat goes out at 1 Hz; the vehicle's heartbeat sets the
//   target system and autopilot flavour.
// - Setpoints stream at `setpoint_hz` (>= 10 Hz) from a background thread as
//   SET_POSITION_TARGET_LOCAL_NED in a body frame with the velocity +
//   yaw-rate type mask, and streaming starts before the mode is requested
//   (PX4 refuses offboard without it). A setpoint not refreshed by the caller
//   for `setpoint_timeout_s` is replaced by zero velocity.
// - Engage: stream, switch mode (PX4 OFFBOARD, ArduPilot GUIDED), arm. The
//   climb is RunTakeoff's (PX4: offboard climb setpoints; ArduPilot:
//   BeginClimb sends NAV_TAKEOFF).
// - Commands: COMMAND_LONG, resent up to three times `command_timeout_s`
//   apart; an IN_PROGRESS ack stops the resending and extends the wait by
//   `command_timeout_s` from each progress ack (30 s at most).
// - Land / return / hold: NAV_LAND / NAV_RETURN_TO_LAUNCH / the autopilot's
//   loiter mode; on success streaming stops.
// - A heartbeat that shows the autopilot left the control mode (a pilot
//   took over) stops streaming at once; only StartOffboard restarts it.
// - Camera: IMAGE_START_CAPTURE (PX4, generic) or DO_DIGICAM_CONTROL (ArduPilot).
#ifndef DOAC_VEHICLE_MAVLINK_VEHICLE_H_
#define DOAC_VEHICLE_MAVLINK_VEHICLE_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "mavlink/udp.h"
#include "vehicle/vehicle.h"

namespace doac {

// Section "vehicle" of the configuration.
struct MavlinkVehicleConfig {
  int sysid = 255;          // our system id (a ground station by default)
  int compid = 190;         // MAV_COMP_ID_MISSIONPLANNER
  double setpoint_hz = 20;  // >= 10
  double setpoint_timeout_s = 0.5;
  double heartbeat_timeout_s = 1.5;
  double command_timeout_s = 1.5;  // per attempt; three attempts
  double takeoff_climb_mps = 1.0;
  std::string frame = "body_offset_ned";  // or "body_ned"
  // The camera's mount angle (0 = horizon, -90 = nadir), reported in
  // telemetry because doac does not read gimbal messages. The default is
  // the conservative one for standoff estimates: set it to your mount.
  double gimbal_pitch_deg = -90;
  // GLOBAL_POSITION_INT / LOCAL_POSITION_NED older than this count as
  // missing (Telemetry::has_gps / has_local false).
  double position_timeout_s = 1.0;
};
MavlinkVehicleConfig MavlinkVehicleFromConfig(const Json& config);  // throws doac::Error

class MavlinkVehicle : public Vehicle {
 public:
  // `udp_url`: "udp://HOST:PORT" or "udp://:PORT". `clock` (seconds) times
  // heartbeats and setpoint freshness; the default is MonotonicSeconds. A
  // simulation running faster than real time passes its own clock.
  MavlinkVehicle(const std::string& udp_url, const MavlinkVehicleConfig& cfg,
                 std::function<double()> clock = {});
  ~MavlinkVehicle() override;

  Telemetry GetTelemetry() override;
  VehicleStatus GetStatus() override;
  void SendVelocity(const Command& cmd) override;
  void TriggerCamera() override;
  VehicleResult StartOffboard() override;
  VehicleResult StopOffboard() override;
  VehicleResult Engage() override;
  VehicleResult BeginClimb(double alt_m) override;
  bool AutopilotClimbs() override { return autopilot_ == mavlink::kMavAutopilotArdupilot; }
  VehicleResult HoldPosition() override;
  VehicleResult Land() override;
  VehicleResult ReturnToLaunch() override;
  double Now() override { return clock_(); }

  // Waits until a vehicle heartbeat arrives; false after `timeout_s`.
  bool WaitConnected(double timeout_s);
  // Sends COMMAND_LONG and waits for its COMMAND_ACK (see the conventions
  // above): ok for ACCEPTED, the matching failure otherwise.
  VehicleResult CommandAndWait(uint16_t command, const float (&params)[7]);
  uint64_t setpoints_sent() const { return setpoints_sent_; }
  // Messages received and handled so far (a lockstep simulation waits on it).
  uint64_t messages_received() const { return received_; }
  uint8_t autopilot() const { return autopilot_; }
  const mavlink::UdpLink& link() const { return *link_; }

 private:
  void RxLoop();
  void TxLoop();
  void Handle(const mavlink::Received& r);
  VehicleResult SetControlMode();
  void SendCommand(uint16_t command, const float (&params)[7], uint8_t target_comp);
  // Builds the setpoint for `c`; caller holds mu_.
  mavlink::SetPositionTargetLocalNed Setpoint(const Command& c, double now) const;

  MavlinkVehicleConfig cfg_;
  std::function<double()> clock_;
  std::unique_ptr<mavlink::UdpLink> link_;
  std::atomic<bool> stop_{false};
  std::thread rx_, tx_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  Telemetry tel_;
  VehicleStatus status_;
  double t0_ = 0;
  double gps_t_ = -1e9, local_t_ = -1e9;  // clock_ of the newest position messages
  uint8_t target_sys_ = 0, target_comp_ = 0;
  std::atomic<uint8_t> autopilot_{0};
  std::map<uint16_t, int> acks_;  // command -> newest result
  Command cmd_;
  double cmd_time_ = -1e9;
  enum class Stream { kNotStarted, kOn, kStopped };
  Stream stream_ = Stream::kNotStarted;
  std::atomic<uint64_t> setpoints_sent_{0};
  std::atomic<uint64_t> received_{0};
};

}  // namespace doac

#endif  // DOAC_VEHICLE_MAVLINK_VEHICLE_H_
