// --config FILE and --set KEY=VALUE: the same two flags, with the same
// checks, on every command that reads configuration (fly, replay, sim,
// sim-vehicle, batch, export, config).
//
//   AddConfigFlags(sub, &args->config, &args->sets);
//
// Right after the command line is parsed (before the command runs) the file
// and every override are checked against the configuration schema
// (core/config_schema.h): an unknown key, a value of the wrong type or out of
// range, a bad relation between keys or a --config that is not a regular
// file stops the command with one line naming the file or --set.
#ifndef DOAC_APPS_DOAC_CONFIG_FLAGS_H_
#define DOAC_APPS_DOAC_CONFIG_FLAGS_H_

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "core/config_schema.h"

namespace doac {

inline void AddConfigFlags(CLI::App* sub, std::string* config, std::vector<std::string>* sets) {
  sub->add_option("--config", *config,
                  "configuration file, YAML or JSON (every key: doac config --dump-defaults)");
  sub->add_option("--set", *sets,
                  "override one configuration key (repeatable): --set key.path=value");
  sub->parse_complete_callback([config, sets] { LoadConfig(*config, *sets); });
}

}  // namespace doac

#endif  // DOAC_APPS_DOAC_CONFIG_FLAGS_H_
