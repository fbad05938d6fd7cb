// doac: detect, orient, approach, capture. One binary, one subcommand per job.
#include <algorithm>
#include <cstdio>
#include <iterator>
#include <map>
#include <new>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "apps/doac/stdout_check.h"
#include "core/closest_name.h"
#include "core/error.h"
#include "perception/process_env.h"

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

namespace {

// Commands that run models set malloc's thresholds and libgomp's spin limit
// before any library starts (perception/process_env.h): the dynamic loader
// calls the executable's .preinit_array before every shared library's
// initialiser.
void Preinit(int argc, char** argv, char** envp) {
  doac::SetModelProcessEnvironment(argc, argv, envp);
}
__attribute__((section(".preinit_array"), used)) void (*const kPreinit)(int, char**,
                                                                        char**) = &Preinit;

int Main(int argc, char** argv) {
  CLI::App app{
      "doac: fly a camera drone so every wildlife photo it keeps is usable for\n"
      "individual re-identification (detect, orient, approach, capture)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "doac 0.1.0");
  app.set_help_all_flag("--help-all", "Print the help of every command");
  for (auto& [name, setup] : doac::app::Registry()) setup(app);
  // The first word names the command. CLI11 would answer a wrong one with "A
  // subcommand is required" (or, with --help, the top-level help and exit 0).
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      names.push_back(sub->get_name());
    }
    const std::string word = argv[1];
    if (std::find(names.begin(), names.end(), word) == names.end()) {
      const std::string best = doac::ClosestName(word, names);
      std::fprintf(stderr, "doac: error: unknown command '%s'%s; doac --help lists them\n",
                   word.c_str(), best.empty() ? "" : (" (did you mean " + best + "?)").c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // A mistyped flag: name it and the closest flag of its command.
    if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr && !app.get_subcommands().empty()) {
      const CLI::App* sub = app.get_subcommands().front();
      std::vector<std::string> flags;
      for (const CLI::Option* o : sub->get_options()) {
        for (const std::string& n : o->get_lnames()) flags.push_back("--" + n);
      }
      for (int i = 2; i < argc; ++i) {
        std::string word = argv[i];
        if (word.rfind("--", 0) != 0) continue;
        word = word.substr(0, word.find('='));
        if (std::find(flags.begin(), flags.end(), word) != flags.end()) continue;
        const std::string best = doac::ClosestName(word, flags);
        std::fprintf(stderr, "doac: error: %s: no such flag of doac %s%s\n", word.c_str(),
                     sub->get_name().c_str(),
                     best.empty() ? "" : (" (did you mean " + best + "?)").c_str());
        return 2;
      }
    }
    // One line naming the flag, as every other error.
    std::string msg = e.what();
    msg = msg.substr(0, msg.find('\n'));
    std::fprintf(stderr, "doac: error: %s\n", msg.c_str());
    return 2;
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

}  // namespace

int main(int argc, char** argv) {
  doac::ReserveStandardStreams();
  return doac::FinishStdout(Main(argc, argv));
}
