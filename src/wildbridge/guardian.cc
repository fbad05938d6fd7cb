#include "wildbridge/guardian.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/error.h"
#include "wildbridge/net.h"

namespace doac::wildbridge {

const char* SafeActionName(SafeAction a) { return a == SafeAction::kReturn ? "return" : "hover"; }

bool ParseSafeAction(const std::string& name, SafeAction* a) {
  if (name == "hover") {
    *a = SafeAction::kHover;
  } else if (name == "return") {
    *a = SafeAction::kReturn;
  } else {
    return false;
  }
  return true;
}

GuardianReport RunGuardian(const GuardianConfig& cfg, int fd) {
  GuardianReport rep;
  std::string pending;
  char buf[256];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF (or a broken pipe): doac is gone
    pending.append(buf, static_cast<size_t>(n));
    if (pending.find("bye\n") != std::string::npos) {
      rep.released = true;
      break;
    }
    if (pending.size() > 4096) pending.erase(0, pending.size() - 8);
  }
  rep.eof_s = Monotonic();
  rep.acted = !rep.released;
  Client app(cfg.client);
  for (int i = 0; i < std::max(1, cfg.zero_repeats); ++i) {
    const CommandResult r = app.Stick(Sticks{});
    if (rep.zero_sent_s < 0 && r.ok()) rep.zero_sent_s = Monotonic();
    rep.result += std::string("stick 0: ") + r.CodeName() + "\n";
  }
  if (rep.released) return rep;  // a clean end: doac chose the aircraft's state itself
  const RouteTable& routes = app.routes();
  const CommandResult r =
      cfg.action == SafeAction::kReturn ? app.Post(routes.rth) : app.Post(routes.abort_mission);
  rep.result += std::string(SafeActionName(cfg.action)) + ": " + r.CodeName() + " " + r.text + "\n";
  return rep;
}

GuardianProcess::GuardianProcess(const std::vector<std::string>& argv) {
  if (argv.empty()) throw Error("wildbridge guardian: no program");
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) {
    throw Error(std::string("wildbridge guardian: pipe: ") + std::strerror(errno));
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(p[0]);
    ::close(p[1]);
    throw Error(std::string("wildbridge guardian: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::dup2(p[0], STDIN_FILENO);  // dup2 clears O_CLOEXEC on the copy
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::close(p[0]);
  pid_ = pid;
  fd_ = p[1];
}

GuardianProcess::~GuardianProcess() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  Reap();
}

void GuardianProcess::Release() {
  if (fd_ >= 0) {
    const char bye[] = "bye\n";
    (void)!::write(fd_, bye, sizeof(bye) - 1);
    ::close(fd_);
    fd_ = -1;
  }
  Reap();
}

void GuardianProcess::Reap() {
  if (pid_ <= 0) return;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
}

}  // namespace doac::wildbridge
