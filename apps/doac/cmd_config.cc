// `doac config`: the configuration schema on the command line.
//
//   doac config --dump-defaults               # every key and its default: config/default.yaml
//   doac config --markdown                    # the reference tables of docs/config.md
//   doac config --config field.yaml --set k=v # check, then print what applies (JSON)
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "apps/doac/config_flags.h"
#include "core/config_schema.h"
#include "core/error.h"

namespace doac::app {
namespace cmd_config {

struct Args {
  bool dump_defaults = false;
  bool markdown = false;
  std::string config;
  std::vector<std::string> sets;
};

void Run(const Args& a) {
  if (a.dump_defaults + a.markdown > 1) throw Error("config: give --dump-defaults or --markdown");
  if (a.dump_defaults) {
    std::fputs(DefaultConfigYaml().c_str(), stdout);
  } else if (a.markdown) {
    std::fputs(ConfigMarkdown().c_str(), stdout);
  } else {
    Json effective = DefaultConfig();
    MergeConfig(&effective, LoadConfig(a.config, a.sets));
    std::printf("%s\n", effective.dump(2).c_str());
  }
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "config",
      "Check a configuration and print what applies (defaults + --config + --set), or print\n"
      "the defaults (--dump-defaults) or the reference tables (--markdown)");
  sub->add_flag("--dump-defaults", a->dump_defaults,
                "print every key with its default, as YAML (config/default.yaml)");
  sub->add_flag("--markdown", a->markdown, "print the reference tables of docs/config.md");
  AddConfigFlags(sub, &a->config, &a->sets);
  sub->callback([a] { Run(*a); });
}

}  // namespace cmd_config

DOAC_COMMAND(config, cmd_config::Setup);

}  // namespace doac::app
