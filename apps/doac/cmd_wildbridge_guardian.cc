// `doac wildbridge-guardian` (hidden): the stick guardian that `doac fly
// --vehicle wildbridge:...` starts beside itself (wildbridge/guardian.h).
// It reads its standard input, a pipe from doac, until EOF; then it sends
// zero sticks and, unless doac said "bye", the safe action.
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include "apps/doac/command.h"
#include "core/error.h"
#include "core/flag_checks.h"
#include "wildbridge/guardian.h"

namespace doac::app {
namespace cmd_wildbridge_guardian {

struct Args {
  std::string host;
  int port = 8080;
  std::string token;
  std::string action = "hover";
  double timeout_s = 1.0;
};

void Run(const Args& a) {
  // Only doac's end ends the guardian: not the terminal's ^C, not a hang-up.
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, SIG_IGN);
  std::signal(SIGHUP, SIG_IGN);
  std::signal(SIGPIPE, SIG_IGN);
  wildbridge::GuardianConfig cfg;
  cfg.client.host = a.host;
  cfg.client.http_port = a.port;
  cfg.client.safety_token = a.token;
  cfg.client.timeout_s = a.timeout_s;
  if (!wildbridge::ParseSafeAction(a.action, &cfg.action)) {
    throw Error("--action " + a.action + ": expected hover or return");
  }
  const wildbridge::GuardianReport r = wildbridge::RunGuardian(cfg, 0);
  if (r.acted) {
    std::fprintf(stderr,
                 "wildbridge guardian: doac ended without a word; zero sticks %.0f ms "
                 "after:\n%s",
                 r.zero_sent_s > 0 ? 1000 * (r.zero_sent_s - r.eof_s) : -1.0, r.result.c_str());
  }
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("wildbridge-guardian",
                                 "zero the WildBridge sticks when doac fly ends (internal)");
  sub->group("");  // not listed: doac fly starts it
  sub->add_option("--host", a->host, "the app's host")->required();
  sub->add_option("--port", a->port, "the app's HTTP port")->check(Within(1, 65535));
  sub->add_option("--token", a->token, "X-Safety-Token to send");
  sub->add_option("--action", a->action, "hover or return");
  sub->add_option("--timeout", a->timeout_s, "per request (s)")->check(Within(0.01, 30));
  sub->callback([a] { Run(*a); });
}

}  // namespace cmd_wildbridge_guardian
DOAC_COMMAND(wildbridge_guardian, cmd_wildbridge_guardian::Setup);
}  // namespace doac::app
