// The stick guardian. The WildBridge app never times out a virtual stick
// (wildbridge.md §6.1), so a ground station that dies mid-command leaves the
// aircraft flying that command. `doac fly` with WildBridge therefore runs a
// small second process that holds the read end of a pipe from doac: when
// doac ends in any way (kill -9 included) the pipe reads EOF, and the
// guardian sends zero sticks and the configured safe action before it exits.
// A clean end says "bye" first: the guardian then sends the zero sticks only
// (doac has already left the aircraft hovering, landing or returning, and a
// return home must not cut into a landing).
//
//   GuardianProcess g({"/proc/self/exe", "wildbridge-guardian", "--host", h, ...});
//   ... fly ...
//   g.Release();  // clean end
#ifndef DOAC_WILDBRIDGE_GUARDIAN_H_
#define DOAC_WILDBRIDGE_GUARDIAN_H_

#include <sys/types.h>

#include <string>
#include <vector>

#include "wildbridge/client.h"

namespace doac::wildbridge {

enum class SafeAction {
  kHover,   // zero sticks, then abortMission (virtual stick off: the aircraft hovers)
  kReturn,  // zero sticks, then RTH
};
// "hover" / "return"; ParseSafeAction is false for anything else.
const char* SafeActionName(SafeAction a);
bool ParseSafeAction(const std::string& name, SafeAction* a);

struct GuardianConfig {
  ClientConfig client;
  SafeAction action = SafeAction::kHover;
  int zero_repeats = 3;  // zero sticks sent back to back (one may be lost)
};

// What the guardian did.
struct GuardianReport {
  bool released = false;    // "bye" came: only the zero sticks were sent
  bool acted = false;       // EOF without "bye": zero sticks and the safe action
  double eof_s = -1;        // Monotonic() when the pipe read EOF
  double zero_sent_s = -1;  // when the first zero stick was answered
  std::string result;       // one line per command sent
};

// Reads `fd` until EOF or a line "bye", then sends the zero sticks and, on
// EOF without "bye", the safe action (each bounded by the client's timeout).
GuardianReport RunGuardian(const GuardianConfig& cfg, int fd);

// Starts `argv` (argv[0]: the program) with the read end of a new pipe as
// its standard input, in its own process group (so a terminal's ^C reaches
// doac, not the guardian). Throws doac::Error when it cannot start.
class GuardianProcess {
 public:
  explicit GuardianProcess(const std::vector<std::string>& argv);
  // Closes the pipe (the guardian acts unless Release was called) and
  // reaps the process.
  ~GuardianProcess();
  GuardianProcess(const GuardianProcess&) = delete;
  GuardianProcess& operator=(const GuardianProcess&) = delete;

  // The clean end: "bye" (the guardian zeroes the sticks, no safe action),
  // then the pipe closes; waits for the guardian.
  void Release();
  pid_t pid() const { return pid_; }

 private:
  void Reap();
  pid_t pid_ = -1;
  int fd_ = -1;  // write end
};

}  // namespace doac::wildbridge

#endif  // DOAC_WILDBRIDGE_GUARDIAN_H_
