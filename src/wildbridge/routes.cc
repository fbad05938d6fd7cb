#include "wildbridge/routes.h"

namespace doac::wildbridge {

const char* AppBuildName(AppBuild b) {
  switch (b) {
    case AppBuild::kJan2026:
      return "jan2026";
    case AppBuild::kMay2026:
      return "may2026";
    case AppBuild::kSafety:
      return "safety";
  }
  return "?";
}

bool ParseAppBuild(const std::string& name, AppBuild* b) {
  for (AppBuild x : {AppBuild::kJan2026, AppBuild::kMay2026, AppBuild::kSafety}) {
    if (name == AppBuildName(x)) {
      *b = x;
      return true;
    }
  }
  return false;
}

RouteTable RoutesFor(AppBuild b) {
  RouteTable r;
  switch (b) {
    case AppBuild::kJan2026:
      r.manual_override = "";
      r.deactivate_manual_override = "";
      break;
    case AppBuild::kMay2026:
      break;
    case AppBuild::kSafety:
      r.goto_waypoint = "/send/gotoWaypointHoldHeading";
      r.release_safety = "/releaseSafetyControl";
      r.safety_token = true;
      break;
  }
  return r;
}

ReplyKind ClassifyReply(const std::string& body) {
  auto starts = [&](const char* p) { return body.rfind(p, 0) == 0; };
  if (starts("REJECTED")) return ReplyKind::kRejected;
  if (starts("Not Found:")) return ReplyKind::kNotFound;
  if (starts("Error processing request")) return ReplyKind::kError;
  if (starts("Invalid")) return ReplyKind::kInvalid;
  return ReplyKind::kDispatched;
}

const char* ReplyKindName(ReplyKind k) {
  switch (k) {
    case ReplyKind::kDispatched:
      return "dispatched";
    case ReplyKind::kRejected:
      return "rejected";
    case ReplyKind::kInvalid:
      return "invalid";
    case ReplyKind::kError:
      return "error";
    case ReplyKind::kNotFound:
      return "not_found";
  }
  return "?";
}

}  // namespace doac::wildbridge
