#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/error.h"
#include "perception/fixture_models.h"
#include "perception/pose_backend.h"

namespace doac {
namespace {

const std::vector<std::string> kNames = {"front", "front-left", "front-right", "left",
                                         "right", "back-left",  "back-right",  "back"};

std::string Scratch() {
  const std::string dir = ::testing::TempDir() + "/doac_tspose_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                          std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// doac.json input sizes below one 14-px patch crashed libtorch (issue 11);
// they, and absurdly large ones, are refused with the file named.
TEST(TorchScriptPoseTest, InputSizeOutsideTheRangeIsRefused) {
  const std::string dir = Scratch();
  const std::vector<float> logits(8, 0.f);
  for (int size : {1, 7, 13, 4097}) {
    const std::string path = dir + "/pose" + std::to_string(size) + ".pt";
    WriteFixedPoseClassifier(path, logits, kNames, {}, size);
    try {
      LoadPoseBackend(path, RuntimeOptions{});
      ADD_FAILURE() << "loaded input_size " << size;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path + ": doac.json \"input_size\" " + std::to_string(size)),
                std::string::npos)
          << what;
    }
  }
  const std::string ok = dir + "/pose14.pt";
  WriteFixedPoseClassifier(ok, logits, kNames, {}, 14);
  EXPECT_EQ(LoadPoseBackend(ok, RuntimeOptions{})->info().input_size, 14);
}

}  // namespace
}  // namespace doac
