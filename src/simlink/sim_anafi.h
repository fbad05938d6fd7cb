// The simulator as a Parrot Anafi: a sim::World behind ARSDK's discovery
// handshake and UDP link, so doac's AnafiVehicle, node-bebop or any ARSDK
// controller can fly it.
//
// - Discovery: a TCP JSON handshake on `discovery_port` (the Anafi's 44444)
//   names our c2d port; the controller's d2c port gets the events.
// - Commands acted on: TakeOff (climbs to ~1 m and hovers), PCMD (tilt
//   percentages become velocities through the same drag model as the
//   controller side, arsdk/piloting.h), moveBy, Landing, Emergency,
//   NavigateHome, the max tilt / vertical speed / rotation speed settings,
//   AllStates / AllSettings, camera take_photo.
// - Events at Anafi-like rates: attitude, speed, altitude and gimbal at
//   `navdata_hz` (5 Hz) on the streamed buffer; GPS position at
//   `position_hz` (1 Hz); flying state, battery, settings and photo
//   progress when they change, on the acknowledged buffer.
// - PCMD stops for `pcmd_timeout_s`: the drone holds position.
// - With `skycontroller`, the drone as reached through a SkyController 3
//   (which relays the link and has its own sticks): the piloting source
//   (skyctrl.CoPilotingState.pilotingSource) is the SkyController's sticks
//   until the controller asks for it (setPilotingSource); while the sticks
//   have it the controller's PCMD are received but not flown (centred
//   sticks: the drone holds position).
//
// Time is the world's: Step(dt) advances it (lockstep tests), Run() paces
// it against the wall clock.
#ifndef DOAC_SIMLINK_SIM_ANAFI_H_
#define DOAC_SIMLINK_SIM_ANAFI_H_

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "arsdk/endpoint.h"
#include "arsdk/net.h"
#include "arsdk/piloting.h"
#include "sim/world.h"

namespace doac {

struct SimAnafiConfig {
  std::string bind_host;                         // "" = all interfaces
  int discovery_port = 44444;                    // 0: any free port
  int c2d_port = 0;                              // 0: any free port (a real Anafi uses 2233)
  bool start_on_ground = false;                  // false: airborne and hovering (handed over)
  arsdk::PilotingLimits limits{20, 2.0, 60};     // reported at connection
  arsdk::PilotingLimits min_limits{5, 0.5, 10};  // bounds of the settings
  arsdk::PilotingLimits max_limits{40, 4.0, 200};
  double drag_per_s = arsdk::kDefaultDragPerS;
  double pcmd_timeout_s = 0.5;
  double takeoff_alt_m = 1.0;
  double climb_mps = 1.0;       // TakeOff
  double descent_mps = 0.7;     // Landing
  double rth_speed_mps = 5.0;   // NavigateHome
  double move_speed_mps = 2.0;  // moveBy
  double move_yaw_dps = 45.0;
  double navdata_hz = 5;
  double position_hz = 1;
  bool skycontroller = false;  // reached through a SkyController (above); false: direct Wi-Fi
  arsdk::EndpointConfig link;
};

class SimAnafi {
 public:
  // Opens the discovery port and the c2d socket (throws doac::Error when a
  // port is taken) and flies `world`, which must outlive this object.
  SimAnafi(sim::World* world, const SimAnafiConfig& cfg);
  ~SimAnafi();

  // Answers handshakes and handles queued commands, waiting up to
  // `timeout_ms` for the first.
  void Service(int timeout_ms);
  // Advances the world by dt and sends whatever events fall due on sim time.
  void Step(double dt);
  // Services and steps against the wall clock at `rate_hz` until `stop`.
  void Run(const std::atomic<bool>& stop, double rate_hz = 50);

  // Fault hooks (the chaos flight, simlink/chaos_target.h), safe from any
  // thread. A dead radio: while false nothing at all is sent.
  void set_transmitting(bool on) { transmitting_ = on; }
  // A lost GPS fix: while false PositionChanged carries 500 (no fix), at
  // its own rate.
  void set_position_valid(bool on) { position_valid_ = on; }
  // The pilot takes the SkyController's sticks: at the next Step the
  // piloting source becomes the SkyController's (and is reported); the
  // controller gets it back only by asking. No effect without
  // `skycontroller`.
  void SimulatePilotTakeover() { pilot_takeover_ = true; }
  // Runs `f` on the world at the next Step, on the stepping thread (e.g.
  // drain the battery).
  void InjectFault(std::function<void(sim::World*)> f);

  int discovery_port() const { return discovery_->port(); }
  int c2d_port() const { return socket_->port(); }
  bool connected() const { return connected_; }
  double now() const { return now_; }  // sim time, readable from any thread
  int32_t flying_state() const { return state_; }
  // arsdk::PilotingSourceKind; kPilotingController without `skycontroller`.
  int32_t piloting_source() const { return source_; }
  uint64_t pcmd_received() const { return pcmds_; }
  uint64_t datagrams_sent() const { return datagrams_sent_; }
  int photos() const { return photos_; }
  const arsdk::PilotingLimits& limits() const { return limits_; }
  // What Step flew during the last call.
  const Command& applied() const { return applied_; }
  arsdk::EndpointStats link_stats() const { return endpoint_->stats(); }
  const sim::World& world() const { return *world_; }

 private:
  void Handle(const arsdk::Message& m);
  void Send(const arsdk::Message& m);
  void SetState(int32_t s);
  void SendAllStates();
  void SendAllSettings();
  void SendNavdata();
  void SendPosition();
  void EndMove(int32_t error);
  bool Airborne() const;

  sim::World* world_;
  SimAnafiConfig cfg_;
  std::unique_ptr<arsdk::DiscoveryServer> discovery_;
  std::unique_ptr<arsdk::UdpSocket> socket_;
  std::unique_ptr<arsdk::Endpoint> endpoint_;
  std::string peer_host_;
  std::atomic<bool> connected_{false};
  std::atomic<bool> transmitting_{true};
  std::atomic<bool> position_valid_{true};
  std::atomic<bool> pilot_takeover_{false};
  std::atomic<int32_t> source_{arsdk::kPilotingController};
  std::mutex fault_mu_;
  std::vector<std::function<void(sim::World*)>> faults_;
  std::atomic<int32_t> state_{0};
  arsdk::PilotingLimits limits_;
  arsdk::Pcmd pcmd_;
  double pcmd_t_ = -1e9;
  // moveBy in progress: target in NED and heading, start for the report.
  bool moving_ = false;
  Eigen::Vector3d move_target_, move_start_;
  double move_yaw_target_ = 0, move_yaw_start_ = 0;
  int32_t home_state_ = arsdk::kHomeAvailable;
  Command applied_;
  double next_nav_ = 0, next_pos_ = 0;
  int battery_pct_ = -1;
  std::atomic<uint64_t> pcmds_{0}, datagrams_sent_{0};
  std::atomic<int> photos_{0};
  std::atomic<double> now_{0};
};

}  // namespace doac

#endif  // DOAC_SIMLINK_SIM_ANAFI_H_
