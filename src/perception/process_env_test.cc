#include "perception/process_env.h"

#include <gtest/gtest.h>

namespace doac {
namespace {

TEST(ProcessEnv, OnlyTheModelCommandsCount) {
  char prog[] = "doac", trace[] = "trace", fly[] = "fly", sim[] = "sim";
  char sim_vehicle[] = "sim-vehicle";
  char* a[] = {prog, trace, nullptr};
  EXPECT_TRUE(RunsModels(2, a));
  char* b[] = {prog, fly, nullptr};
  EXPECT_TRUE(RunsModels(2, b));
  char* c[] = {prog, sim, nullptr};
  EXPECT_FALSE(RunsModels(2, c));
  char* d[] = {prog, sim_vehicle, nullptr};
  EXPECT_FALSE(RunsModels(2, d));
  EXPECT_FALSE(RunsModels(1, a));
}

TEST(ProcessEnv, EnvHasMatchesWholeNamesOnly) {
  char a[] = "GOMP_SPINCOUNT_X=1", b[] = "PATH=/bin", c[] = "OMP_WAIT_POLICY=passive";
  char* env[] = {a, b, c, nullptr};
  EXPECT_FALSE(EnvHas(env, "GOMP_SPINCOUNT"));  // a longer name is another variable
  EXPECT_TRUE(EnvHas(env, "PATH"));
  EXPECT_TRUE(EnvHas(env, "OMP_WAIT_POLICY"));
  EXPECT_FALSE(EnvHas(env, "OMP_WAIT"));
  EXPECT_FALSE(EnvHas(nullptr, "PATH"));
}

}  // namespace
}  // namespace doac
