// doac: detect, orient, approach, capture. One binary, one subcommand per job.
#include <cstdio>
#include <map>
#include <new>
#include <string>

#include "apps/doac/command.h"
#include "core/error.h"

namespace doac::app {
namespace {
std::map<std::string, CommandSetup>& Registry() {
  static std::map<std::string, CommandSetup> r;
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(const std::string& name, CommandSetup setup) {
  Registry()[name] = std::move(setup);
}

}  // namespace doac::app

int main(int argc, char** argv) {
  CLI::App app{
      "doac: fly a camera drone so every wildlife photo it keeps is usable for\n"
      "individual re-identification (detect, orient, approach, capture)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "doac 0.1.0");
  for (auto& [name, setup] : doac::app::Registry()) setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const doac::Error& e) {
    std::fprintf(stderr, "doac: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "doac: error: out of memory (a flag or an input asks for more than this machine "
                 "has)\n");
    return 1;
  } catch (const std::exception& e) {
    // One line: library errors may carry a stack trace after the first.
    std::string msg = e.what();
    msg = msg.substr(0, msg.find('\n'));
    std::fprintf(stderr, "doac: error: %s\n", msg.c_str());
    return 1;
  }
  return 0;
}
