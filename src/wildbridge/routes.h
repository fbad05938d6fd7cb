// Which WildBridge build doac talks to, the routes that build serves, and
// what its reply texts mean (wildbridge.md §4, §10).
//
// Every reply is "200 OK": the body is the only verdict, and it only says
// that the command was parsed and dispatched. Outcomes show in telemetry.
//
//   ClassifyReply("Takeoff command sent.")               -> kDispatched
//   ClassifyReply("REJECTED: Manual override active...")  -> kRejected
//   ClassifyReply("Not Found: /send/gotoWP")              -> kNotFound
#ifndef DOAC_WILDBRIDGE_ROUTES_H_
#define DOAC_WILDBRIDGE_ROUTES_H_

#include <string>

namespace doac::wildbridge {

enum class AppBuild {
  kJan2026,  // alejp1998@715b2ba: no manual-override latch, no /get routes
  kMay2026,  // upstream as of 2026-05-22 (jbravoMlg@9490ede), the spec's normative build
  kSafety,   // newer upstream (b79b2630): X-Safety-Token authority, renamed waypoint routes
};
// "jan2026", "may2026", "safety".
const char* AppBuildName(AppBuild b);
// The inverse; false for an unknown name.
bool ParseAppBuild(const std::string& name, AppBuild* b);

// The routes of one build ("" where the build has none).
struct RouteTable {
  std::string config = "/config";  // GET
  std::string takeoff = "/send/takeoff";
  std::string land = "/send/land";
  std::string rth = "/send/RTH";
  std::string stick = "/send/stick";
  std::string enable_virtual_stick = "/send/enableVirtualStick";
  std::string abort_mission = "/send/abortMission";
  std::string abort_all = "/send/abortAll";
  std::string gimbal_pitch = "/send/gimbal/pitch";
  std::string manual_override = "/get/isManualOverrideActive";  // POST, "true"/"false"
  std::string deactivate_manual_override = "/send/deactivateManualOverride";
  std::string goto_waypoint = "/send/gotoWPwithPID";  // lat,lon,alt,yaw,maxSpeed
  std::string release_safety = "";                    // POST, SAFETY only
  bool safety_token = false;                          // X-Safety-Token is understood
};
RouteTable RoutesFor(AppBuild b);

// The token the newer build hardcodes (djiInterfaceSafety.py: SAFETY_TOKEN).
constexpr const char* kAppSafetyToken = "98";

enum class ReplyKind {
  kDispatched,  // parsed and handed to the DJI SDK (not "done")
  kRejected,    // "REJECTED: ..." (manual override, the safety computer's authority)
  kInvalid,     // "Invalid input..." / "Invalid altitude value"
  kError,       // "Error processing request: ..." (nothing was executed)
  kNotFound,    // "Not Found: <uri>": this build has no such route
};
ReplyKind ClassifyReply(const std::string& body);
// "dispatched", "rejected", "invalid", "error", "not_found".
const char* ReplyKindName(ReplyKind k);

// The reply texts the app sends (ACT:1983-2190), shared by the emulator and
// the tests.
namespace text {
constexpr const char* kTakeoff = "Takeoff command sent.";
constexpr const char* kLand = "Landing command sent.";
constexpr const char* kRth = "Return to home command sent.";
constexpr const char* kManualOverrideRejected =
    "REJECTED: Manual override active. Deactivate manual override first.";
constexpr const char* kSafetyRejected =
    "REJECTED: Safety Computer is in control. Pilot commands are blocked.";
constexpr const char* kReleaseRejected =
    "REJECTED: only the Safety Computer can release safety control.";
constexpr const char* kReleased = "Safety control released. Pilot Computer is back in control.";
constexpr const char* kDeactivated =
    "Manual override deactivated. Autonomous commands are now allowed.";
constexpr const char* kGetHelp =
    "Use POST for commands. Telemetry available on port 8081. Config available at GET /config";
}  // namespace text

}  // namespace doac::wildbridge

#endif  // DOAC_WILDBRIDGE_ROUTES_H_
