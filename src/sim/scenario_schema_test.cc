// Every built-in scenario names only keys of the configuration schema, so a
// scenario file written like it passes the checks doac sim applies to files.
#include <gtest/gtest.h>

#include "core/config_schema.h"
#include "core/error.h"
#include "sim/scenario.h"

namespace doac::sim {
namespace {

TEST(ScenarioSchemaTest, BuiltinScenariosPassTheSchema) {
  for (const std::string& name : BuiltinScenarioNames()) {
    const Json overlay = LoadScenario(name);
    EXPECT_NO_THROW(CheckConfigLayer(overlay, name)) << name;
    Json merged = DefaultConfig();
    MergeConfig(&merged, overlay);
    EXPECT_NO_THROW(CheckConfigRelations(merged)) << name;
    EXPECT_NO_THROW(WorldConfigFromConfig(merged)) << name;
  }
}

}  // namespace
}  // namespace doac::sim
