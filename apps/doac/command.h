// Subcommand registration. Each apps/doac/cmd_*.cc defines one subcommand
// and registers it with a static DOAC_COMMAND, so adding a command touches
// no shared file:
//
//   static void Setup(CLI::App& app) {
//     auto* sub = app.add_subcommand("sim", "Fly a simulated mission");
//     ...
//     sub->callback([=] { ... });   // throw doac::Error on bad input
//   }
//   DOAC_COMMAND(sim, Setup);
//
// Each cmd_<name>.cc keeps its helpers in namespace doac::app::cmd_<name>,
// not an anonymous one: the unity build (DOAC_UNITY_BUILD) compiles several
// commands in one translation unit, where file-local names would collide.
#ifndef DOAC_APPS_DOAC_COMMAND_H_
#define DOAC_APPS_DOAC_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace doac::app {

using CommandSetup = std::function<void(CLI::App&)>;

struct CommandRegistrar {
  CommandRegistrar(const std::string& name, CommandSetup setup);
};

// Exit status for a command that ran but failed in a way that is not a
// doac::Error (e.g. a test-style check); throw CLI::RuntimeError(code).

}  // namespace doac::app

#define DOAC_COMMAND(name, setup) \
  static ::doac::app::CommandRegistrar doac_command_registrar_##name(#name, setup)

#endif  // DOAC_APPS_DOAC_COMMAND_H_
