// Helpers for doac_ui's tests.
#ifndef DOAC_UI_TEST_UTIL_H_
#define DOAC_UI_TEST_UTIL_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace doac::ui::testing_util {

// A fresh folder for the running test: TempDir/<suite>_<test>_<pid>.
inline std::string ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      (std::string(info->test_suite_name()) + "_" + info->name() + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace doac::ui::testing_util

#endif  // DOAC_UI_TEST_UTIL_H_
