#include "tests/cli/run_doac.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>

namespace doac::testing {

std::string DoacBinary() { return DOAC_BIN; }

namespace {

FILE* Start(const std::string& args, int timeout_s) {
  const std::string cmd =
      "timeout " + std::to_string(timeout_s) + " " + DoacBinary() + " " + args + " 2>&1";
  return ::popen(cmd.c_str(), "r");
}

RunResult Finish(FILE* p) {
  RunResult r;
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int st = ::pclose(p);
  if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) r.status = 128 + WTERMSIG(st);
  return r;
}

}  // namespace

RunResult RunDoac(const std::string& args, int timeout_s) { return Finish(Start(args, timeout_s)); }

RunResult RunShell(const std::string& script, int timeout_s) {
  return Finish(
      ::popen(("timeout " + std::to_string(timeout_s) + " sh -c '" + script + "'").c_str(), "r"));
}

std::vector<RunResult> RunDoacAll(const std::vector<std::string>& args, int timeout_s) {
  // Outputs here are small (help texts), far below a pipe's buffer, so
  // reading one after the other never blocks a writer.
  std::vector<FILE*> running;
  for (const std::string& a : args) running.push_back(Start(a, timeout_s));
  std::vector<RunResult> out;
  for (FILE* p : running) out.push_back(Finish(p));
  return out;
}

}  // namespace doac::testing
