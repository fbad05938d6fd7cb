// Virtual sticks (wildbridge.md §6.1): `POST /send/stick` with
// "leftX,leftY,rightX,rightY", each nominally in [-1, 1], in DJI's Mode 2
// layout: left X = yaw rate, left Y = throttle (climb), right X = roll
// (right), right Y = pitch (forward), all in the aircraft's body frame.
//
// The app latches the last value and has no watchdog: a stick persists
// until the next one. The full-scale speeds depend on the aircraft and its
// speed level, so doac's configuration gives them (StickScale).
#ifndef DOAC_WILDBRIDGE_STICKS_H_
#define DOAC_WILDBRIDGE_STICKS_H_

#include <string>

#include "core/types.h"

namespace doac::wildbridge {

// What a full stick deflection flies (configuration keys
// vehicle.wildbridge.stick_*).
struct StickScale {
  double horizontal_mps = 5;  // forward / lateral speed at stick 1.0
  double vertical_mps = 3;    // climb / descent rate at stick 1.0
  double yaw_rate_dps = 60;   // yaw rate at stick 1.0
  double limit = 1.0;         // |stick| is clamped to this (the app's own client uses 0.3)
};

struct Sticks {
  double left_x = 0;   // yaw rate, + clockwise
  double left_y = 0;   // throttle, + up
  double right_x = 0;  // roll, + right
  double right_y = 0;  // pitch, + forward
  bool IsZero() const { return left_x == 0 && left_y == 0 && right_x == 0 && right_y == 0; }
  // The request body: "0.1000,-0.2500,0.0000,0.0000".
  std::string Body() const;
};

// Body-frame velocity and yaw rate (doac's Command, SI units, +down) to
// sticks; *saturated (optional) says whether an axis was clamped.
Sticks SticksFromCommand(const Command& cmd, const StickScale& scale, bool* saturated = nullptr);
// The inverse, for the emulator's aircraft: what a stick flies.
Command CommandFromSticks(const Sticks& s, const StickScale& scale);

// Parses a /send/stick body as the app does (four comma-separated numbers,
// Kotlin toFloat; extra fields ignored). False, with the exception text the
// app would report in *err, otherwise.
bool ParseStickBody(const std::string& body, Sticks* s, std::string* err);

}  // namespace doac::wildbridge

#endif  // DOAC_WILDBRIDGE_STICKS_H_
