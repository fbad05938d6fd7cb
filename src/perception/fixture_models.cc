#include "perception/fixture_models.h"

#include <sstream>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "perception/checkpoint.h"
#include "perception/model_files.h"
#include "perception/vit_script.h"
#include "perception/vit_weights.h"
#include "perception/yolo11_script.h"

namespace doac {
namespace {

constexpr int kNumPublishedPoses = 8;

void CheckImgsz(int imgsz, const std::string& path) {
  if (imgsz < 32 || imgsz % 32 != 0) throw Error(path + ": fixture imgsz must be a multiple of 32");
}

// A detector output [1, 4+nc, anchors] whose anchor i < boxes.size()
// carries boxes[i] (score on its class) and every other anchor scores 0.
torch::Tensor FixedBoxesOutput(const std::string& path, const std::vector<FixtureBox>& boxes,
                               int nc, int64_t anchors) {
  if (static_cast<int64_t>(boxes.size()) > anchors) throw Error(path + ": more boxes than anchors");
  torch::Tensor out = torch::zeros({1, 4 + nc, anchors});
  auto acc = out.accessor<float, 3>();
  for (size_t i = 0; i < boxes.size(); ++i) {
    const FixtureBox& b = boxes[i];
    if (b.cls < 0 || b.cls >= nc) throw Error(path + ": fixture box class out of range");
    acc[0][0][i] = b.cx;
    acc[0][1][i] = b.cy;
    acc[0][2][i] = b.w;
    acc[0][3][i] = b.h;
    acc[0][4 + b.cls][i] = b.score;
  }
  return out;
}

}  // namespace

void WriteFixedDetector(const std::string& path, const std::vector<FixtureBox>& boxes,
                        const std::vector<std::string>& names, int imgsz) {
  CheckImgsz(imgsz, path);
  const int nc = static_cast<int>(names.size());
  if (nc == 0) throw Error(path + ": a fixture detector needs at least one class name");
  const torch::Tensor out = FixedBoxesOutput(path, boxes, nc, YoloAnchorCount(imgsz));
  torch::jit::Module m("FixedDetector");
  m.register_buffer("out", out);
  m.define(R"JIT(
def forward(self, x):
    return self.out.clone()
)JIT");
  SaveModule(m, path, {{"config.txt", YoloConfigJson(names, imgsz)}});
}

void WriteRedBlobDetector(const std::string& path, const std::vector<std::string>& names, int imgsz,
                          float red_threshold) {
  CheckImgsz(imgsz, path);
  const int nc = static_cast<int>(names.size());
  if (nc == 0) throw Error(path + ": a fixture detector needs at least one class name");
  torch::jit::Module m("RedBlobDetector");
  m.register_attribute("threshold", c10::FloatType::get(), static_cast<double>(red_threshold));
  m.register_attribute("rows", c10::IntType::get(), static_cast<int64_t>(4 + nc));
  m.register_attribute("anchors", c10::IntType::get(), YoloAnchorCount(imgsz));
  m.define(R"JIT(
def forward(self, x):
    t = self.threshold
    mask = (x[0, 0] > t) & (x[0, 1] < t) & (x[0, 2] < t)
    out = torch.zeros([1, self.rows, self.anchors], dtype=x.dtype, device=x.device)
    if bool(mask.any()):
        rows = torch.nonzero(mask.any(1))
        cols = torch.nonzero(mask.any(0))
        y1 = rows.min().to(x.dtype)
        y2 = rows.max().to(x.dtype) + 1.0
        x1 = cols.min().to(x.dtype)
        x2 = cols.max().to(x.dtype) + 1.0
        out[0, 0, 0] = (x1 + x2) / 2.0
        out[0, 1, 0] = (y1 + y2) / 2.0
        out[0, 2, 0] = x2 - x1
        out[0, 3, 0] = y2 - y1
        out[0, 4, 0] = 0.9
    return out
)JIT");
  SaveModule(m, path, {{"config.txt", YoloConfigJson(names, imgsz)}});
}

void WriteRaisingDetector(const std::string& path, const std::vector<std::string>& names,
                          const std::string& message, int imgsz) {
  CheckImgsz(imgsz, path);
  const int nc = static_cast<int>(names.size());
  if (nc == 0) throw Error(path + ": a fixture detector needs at least one class name");
  if (message.find_first_of("\"\\\n") != std::string::npos) {
    throw Error(path + ": the fixture's message must not hold quotes, backslashes or newlines");
  }
  torch::jit::Module m("RaisingDetector");
  m.register_buffer("out", FixedBoxesOutput(path, {}, nc, YoloAnchorCount(imgsz)));
  // doac's blank input is 114/255 grey everywhere. (`assert` raises
  // AssertionError; define() cannot name RuntimeError.)
  m.define(R"JIT(
def forward(self, x):
    assert bool((x - 114.0 / 255.0).abs().max() <= 0.002), ")JIT" +
           message + R"JIT("
    return self.out.clone()
)JIT");
  SaveModule(m, path, {{"config.txt", YoloConfigJson(names, imgsz)}});
}

void WriteFixedPoseClassifier(const std::string& path, const std::vector<float>& logits,
                              const std::vector<std::string>& class_names,
                              const std::vector<std::string>& extra_classes, int input_size,
                              bool sidecar_json) {
  if (logits.size() != class_names.size() || logits.empty())
    throw Error(path + ": fixture classifier needs one logit per class name");
  torch::jit::Module m("FixedPoseClassifier");
  m.register_buffer("logits", torch::tensor(logits, torch::kFloat32));
  m.define(R"JIT(
def forward(self, x):
    return self.logits.unsqueeze(0).repeat([x.size(0), 1])
)JIT");
  PoseModelInfo meta;
  meta.class_names = class_names;
  meta.extra_classes = extra_classes;
  meta.input_size = input_size;
  const std::string json = PoseMetaJson(meta);
  if (sidecar_json) {
    SaveModule(m, path, {});
    WriteFileAtomic(path + ".json", json + "\n");
  } else {
    SaveModule(m, path, {{"doac.json", json}});
  }
}

void WriteRandomYolo11(const std::string& path, char scale, const std::vector<std::string>& names,
                       int imgsz, uint64_t seed) {
  CheckImgsz(imgsz, path);
  if (names.empty()) throw Error(path + ": a detector needs at least one class name");
  torch::jit::Module m = BuildYolo11Script(scale, static_cast<int>(names.size()), imgsz, seed);
  SaveModule(m, path, {{"config.txt", YoloConfigJson(names, imgsz)}});
}

void WriteRandomYolo11WithBoxes(const std::string& path, char scale,
                                const std::vector<std::string>& names,
                                const std::vector<FixtureBox>& boxes, int imgsz, uint64_t seed) {
  CheckImgsz(imgsz, path);
  const int nc = static_cast<int>(names.size());
  if (nc == 0) throw Error(path + ": a detector needs at least one class name");
  if (boxes.empty()) throw Error(path + ": give at least one box");
  const torch::Tensor fixed = FixedBoxesOutput(path, boxes, nc, static_cast<int64_t>(boxes.size()));
  torch::jit::Module m("Yolo11WithBoxes");
  m.register_module("yolo", BuildYolo11Script(scale, nc, imgsz, seed));
  m.register_buffer("fixed", fixed);
  m.register_attribute("k", c10::IntType::get(), static_cast<int64_t>(boxes.size()));
  m.define(R"JIT(
def forward(self, x):
    y = self.yolo.forward(x).clone()
    y[:, :, 0:self.k] = self.fixed
    return y
)JIT");
  SaveModule(m, path, {{"config.txt", YoloConfigJson(names, imgsz)}});
}

void WriteRandomVitClassifier(const std::string& path, uint64_t seed, int depth, int input_size) {
  if (depth < 1 || depth > 12) throw Error(path + ": ViT-S/14 depth must be 1..12");
  if (input_size < 14) throw Error(path + ": input size must be >= 14");
  const VitWeights w = RandomVitWeights(VitSize::kSmall, kNumPublishedPoses, seed, depth);
  PoseModelInfo meta;
  meta.class_names = {"front", "front-left", "front-right", "left",
                      "right", "back-left",  "back-right",  "back"};
  meta.input_size = input_size;
  SaveClassifier(BuildVitClassifierScript(w), path, meta);
}

void WriteRandomVitCheckpoint(const std::string& path, uint64_t seed, int depth) {
  if (depth < 1 || depth > 12) throw Error(path + ": ViT-S/14 depth must be 1..12");
  const VitWeights w = RandomVitWeights(VitSize::kSmall, kNumPublishedPoses, seed, depth);
  CheckpointWriteOptions opts;
  opts.class_names = {"front", "front-left", "front-right", "left",
                      "right", "back-left",  "back-right",  "back"};
  SaveVitCheckpoint(w, path, opts);
}

void WriteColourEmbedder(const std::string& path, int input_size, int output_dims) {
  if (input_size < 8 || input_size % 2) throw Error(path + ": input_size must be even, >= 8");
  torch::jit::Module m("ColourEmbedder");
  m.register_attribute("extra_dims", c10::IntType::get(), output_dims - 2);
  m.define(R"JIT(
def forward(self, x):
    h = x.size(2) // 2
    w = x.size(3) // 2
    q = [x[:, :, :h, :w], x[:, :, :h, w:], x[:, :, h:, :w], x[:, :, h:, w:]]
    parts = []
    for p in q:
        c = p.mean([2, 3])
        parts.append(c - c.mean(1, keepdim=True))
    y = torch.cat(parts, 1)
    for i in range(self.extra_dims):
        y = y.unsqueeze(-1)
    return y
)JIT");
  SaveModule(m, path, {{"doac.json", "{\"input_size\": " + std::to_string(input_size) + "}"}});
}

}  // namespace doac
