// Runs the doac binary under test (DOAC_BIN, set by CMake) and returns its
// exit status and everything it printed (stdout and stderr together).
#ifndef DOAC_TESTS_CLI_RUN_DOAC_H_
#define DOAC_TESTS_CLI_RUN_DOAC_H_

#include <string>
#include <vector>

namespace doac::testing {

struct RunResult {
  int status = -1;     // exit status; 128+N when killed by signal N
  std::string output;  // stdout and stderr
};

// `args` is appended to the binary's path and run by /bin/sh under
// `timeout SECONDS`, so a command that should have been refused but runs
// instead ends with status 124 rather than hanging the test.
RunResult RunDoac(const std::string& args, int timeout_s = 60);

// Several runs at once (each doac start costs about a second of loading
// libraries): the results in the order of `args`.
std::vector<RunResult> RunDoacAll(const std::vector<std::string>& args, int timeout_s = 60);

// Runs a /bin/sh script (its own redirections; no single quotes) under
// `timeout SECONDS`: its exit status and what it printed on stdout.
RunResult RunShell(const std::string& script, int timeout_s = 60);
// The path of the binary under test.
std::string DoacBinary();

}  // namespace doac::testing

#endif  // DOAC_TESTS_CLI_RUN_DOAC_H_
