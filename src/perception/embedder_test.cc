// Embedding models for `doac identify --model`: loaded, checked and run;
// refused in one line naming the file.
#include "perception/embedder.h"

#include <gtest/gtest.h>
#include <torch/script.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "perception/fixture_models.h"
#include "perception/model_files.h"

namespace doac {
namespace {
namespace fs = std::filesystem;

std::string Scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path p = fs::path(::testing::TempDir()) /
                     (std::string("embedder_") + info->name() + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

double Cosine(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

TEST(Embedder, UnitVectorsThatTellColoursApart) {
  const std::string d = Scratch();
  WriteColourEmbedder(d + "/e.torchscript", 32);
  const std::unique_ptr<Embedder> e = LoadEmbedder(d + "/e.torchscript", {});
  EXPECT_EQ(e->dim(), 12);
  EXPECT_EQ(e->input_size(), 32);
  const cv::Mat red(90, 140, CV_8UC3, cv::Scalar(30, 40, 220));  // BGR
  const cv::Mat red2(60, 50, CV_8UC3, cv::Scalar(50, 60, 200));
  const cv::Mat green(90, 140, CV_8UC3, cv::Scalar(40, 200, 30));
  const std::vector<float> a = e->Embed(red), b = e->Embed(red2), c = e->Embed(green);
  ASSERT_EQ(a.size(), 12u);
  EXPECT_NEAR(Cosine(a, a), 1.0, 1e-5);
  EXPECT_GT(Cosine(a, b), 0.95);
  EXPECT_LT(Cosine(a, c), 0.2);
}

void ExpectRefused(const std::string& path, const std::string& what) {
  try {
    LoadEmbedder(path, {});
    ADD_FAILURE() << "loaded " << path;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path, 0), 0u) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(Embedder, RefusesMissingForeignWrongShapeAndFailingModels) {
  const std::string d = Scratch();
  ExpectRefused(d + "/none.torchscript", "");
  WriteFileAtomic(d + "/text.torchscript", "not a model\n");
  ExpectRefused(d + "/text.torchscript", "");
  WriteColourEmbedder(d + "/shape.torchscript", 32, 3);
  ExpectRefused(d + "/shape.torchscript", "output shape [1, 12, 1]");
  torch::jit::Module raising("Raising");
  raising.define(R"JIT(
def forward(self, x):
    assert bool(x.sum() < -1.0), "no embedding today"
    return x.mean([2, 3])
)JIT");
  SaveModule(raising, d + "/raise.torchscript", {});
  ExpectRefused(d + "/raise.torchscript", "no embedding today");
  torch::jit::Module ok("Fine");
  ok.define("def forward(self, x):\n    return x.mean([2, 3])\n");
  SaveModule(ok, d + "/meta.torchscript", {{"doac.json", "{\"input_size\": 3}"}});
  ExpectRefused(d + "/meta.torchscript", "input_size");
  SaveModule(ok, d + "/std.torchscript", {{"doac.json", "{\"std\": [1, 0, 1]}"}});
  ExpectRefused(d + "/std.torchscript", "\"std\" must be positive");
}

}  // namespace
}  // namespace doac
