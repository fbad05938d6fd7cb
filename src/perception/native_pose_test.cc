#include <gtest/gtest.h>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "perception/checkpoint.h"
#include "perception/pose_backend.h"
#include "perception/vit_script.h"

namespace doac {
namespace {

const std::vector<std::string> kNames = {"front", "front-left", "front-right", "left",
                                         "right", "back-left",  "back-right",  "back"};

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/doac_native_" + std::to_string(::getpid()) + "_" + name;
}

RuntimeOptions NoWarmup() {
  RuntimeOptions rt;
  rt.warmup = 0;
  return rt;
}

TEST(NativePoseTest, PublishedStyleCheckpointRunsAsPoseBackend) {
  VitWeights w = RandomVitWeights(VitSize::kSmall, 8, 51, /*depth=*/1);
  const std::string path = TempPath("pose.pth");
  CheckpointWriteOptions o;
  o.class_names = kNames;
  SaveVitCheckpoint(w, path, o);
  auto backend = LoadNativePoseBackend(path, NoWarmup(), {});
  EXPECT_EQ(backend->info().class_names, kNames);
  EXPECT_EQ(backend->info().input_size, 224);
  torch::Tensor x = torch::randn({3, 3, 224, 224});
  torch::jit::Module ref = BuildVitClassifierScript(w);
  torch::NoGradGuard no_grad;
  torch::Tensor want = ref.forward({x}).toTensor();
  torch::Tensor got = backend->Logits(x);
  ASSERT_EQ(got.sizes(), want.sizes());
  EXPECT_LT((got - want).abs().max().item<double>(), 1e-4);
}

TEST(NativePoseTest, ClassNamesFromOverrideOrSidecarElseRefused) {
  VitWeights w = RandomVitWeights(VitSize::kSmall, 8, 52, /*depth=*/1);
  const std::string path = TempPath("nonames.pth");
  SaveVitCheckpoint(w, path);
  try {
    LoadNativePoseBackend(path, NoWarmup(), {});
    ADD_FAILURE() << "loaded without class names";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ".json"), std::string::npos) << e.what();
  }
  std::vector<std::string> canonical = {"front", "front-left", "left",  "back-left",
                                        "back",  "back-right", "right", "front-right"};
  EXPECT_EQ(LoadNativePoseBackend(path, NoWarmup(), canonical)->info().class_names, canonical);
  EXPECT_THROW(LoadNativePoseBackend(path, NoWarmup(), {"left", "right"}), Error);
  PoseModelInfo meta;
  meta.class_names = kNames;
  meta.input_size = 168;
  WriteFileAtomic(path + ".json", ClassifierMetaJson(meta));
  auto backend = LoadNativePoseBackend(path, NoWarmup(), {});
  EXPECT_EQ(backend->info().class_names, kNames);
  EXPECT_EQ(backend->info().input_size, 168);
  EXPECT_EQ(backend->Logits(torch::zeros({1, 3, 168, 168})).size(1), 8);
  WriteFileAtomic(path + ".json", "{not json");
  EXPECT_THROW(LoadNativePoseBackend(path, NoWarmup(), {}), Error);
}

TEST(NativePoseTest, BackboneOnlyCheckpointIsRefused) {
  const std::string path = TempPath("backbone.pth");
  SaveVitCheckpoint(RandomVitWeights(VitSize::kSmall, 0, 53, /*depth=*/1), path);
  try {
    LoadNativePoseBackend(path, NoWarmup(), kNames);
    ADD_FAILURE() << "loaded without a head";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no classifier head"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace doac
