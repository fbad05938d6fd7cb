// Small real TorchScript model files for tests and demos, written with
// torch::jit::Module::define. This header is torch-free, so tests anywhere in
// doac (replay, simulator, CLI) can make the models they load through
// MakePerceiver. Every writer throws doac::Error when it can't write `path`.
#ifndef DOAC_PERCEPTION_FIXTURE_MODELS_H_
#define DOAC_PERCEPTION_FIXTURE_MODELS_H_

#include <cstdint>
#include <string>
#include <vector>

namespace doac {

// One box in the detector's INPUT pixels (the letterboxed imgsz x imgsz image),
// as ultralytics writes it: centre and size, class id and its score.
struct FixtureBox {
  float cx = 0, cy = 0, w = 0, h = 0;
  int cls = 0;
  float score = 0.9f;
};

// A detector in the ultralytics TorchScript export format: input float
// [1,3,imgsz,imgsz], output [1, 4+nc, A] (nc = names.size(); A = 8400 at 640,
// i.e. the anchor count of strides 8/16/32), extra file config.txt holding
// {"names": {"0": ..}, "imgsz": [imgsz, imgsz], "stride": 32, "task": "detect"}.
// The output ignores the image: anchor i < boxes.size() carries boxes[i]
// (score on its class, 0 elsewhere); every other anchor scores 0.
void WriteFixedDetector(const std::string& path, const std::vector<FixtureBox>& boxes_in_input_px,
                        const std::vector<std::string>& names, int imgsz = 640);

// A detector in the same format that really looks at the image: it reports
// one box of class 0 (score 0.9) around all pixels whose red channel exceeds
// `red_threshold` (0..1) while green and blue stay below it, e.g. a red
// animal drawn by a simulator on a green/grey background. No such pixel: no
// box above 0. Useful for closed-loop tests whose animal moves.
void WriteRedBlobDetector(const std::string& path, const std::vector<std::string>& names,
                          int imgsz = 640, float red_threshold = 0.5f);

// A detector in the same format that passes doac's load-time checks (its
// output for the blank grey input doac warms up with is WriteFixedDetector's
// with no box) and raises RuntimeError(`message`) inside forward on any
// other input, i.e. on every real frame: a model failing mid-run.
// `message` must not hold quotes or backslashes.
void WriteRaisingDetector(const std::string& path, const std::vector<std::string>& names,
                          const std::string& message, int imgsz = 640);

// A pose classifier: input float [N,3,S,S], output [N,K] where every row is
// `logits` (K = logits.size() = class_names.size(): one name per logit, in
// output order; extra_classes lists which of those names are not poses).
// Metadata go into the extra file doac.json, or, when
// `sidecar_json` is true, into `<path>.json` instead.
void WriteFixedPoseClassifier(const std::string& path, const std::vector<float>& logits,
                              const std::vector<std::string>& class_names,
                              const std::vector<std::string>& extra_classes = {},
                              int input_size = 224, bool sidecar_json = false);

// A YOLO11-architecture detector (scale 'n', 's', 'm', 'l' or 'x') with
// RANDOM weights in the ultralytics export format (config.txt, output
// [1, 4+nc, A]): the cost of a trained model, none of its skill (the class
// biases start at ultralytics' prior, so it reports almost nothing).
void WriteRandomYolo11(const std::string& path, char scale, const std::vector<std::string>& names,
                       int imgsz = 640, uint64_t seed = 0);

// The same random YOLO11, run in full on every frame, whose first
// boxes.size() anchors then carry `boxes_in_input_px` (as WriteFixedDetector):
// a trained detector's cost and a steady set of detections, so that
// benchmarks of the whole pipeline also run the pose classifier each frame.
void WriteRandomYolo11WithBoxes(const std::string& path, char scale,
                                const std::vector<std::string>& names,
                                const std::vector<FixtureBox>& boxes_in_input_px, int imgsz = 640,
                                uint64_t seed = 0);

// A DINOv2 ViT-S/14 + MLP head (LayerNorm -> 256 -> 128 -> 8) classifier with
// RANDOM weights (deterministic per seed), written as TorchScript with
// doac.json (class names in the published checkpoint's order: front,
// front-left, front-right, left, right, back-left, back-right, back). Same
// architecture and cost as a trained one; its poses mean nothing. `depth`
// below 12 makes a shallower (cheaper) model for tests.
void WriteRandomVitClassifier(const std::string& path, uint64_t seed = 0, int depth = 12,
                              int input_size = 224);

// The same weights as WriteRandomVitClassifier(seed, depth) as a torch.save
// checkpoint (backbone. + head. keys, class_names), the file the native
// DINOv2 backend loads.
void WriteRandomVitCheckpoint(const std::string& path, uint64_t seed = 0, int depth = 12);

// An embedding model for `doac identify --model` (perception/embedder.h):
// input float [N,3,S,S], output [N,12]: the mean of each channel over each
// quarter of the crop, less the mean of the three channels there, so crops
// of different colours point different ways. input_size S goes into
// doac.json. `output_dims` other than 2 makes a model of the wrong shape
// (output [N,12,1] and so on), for the load-time checks.
void WriteColourEmbedder(const std::string& path, int input_size = 32, int output_dims = 2);

}  // namespace doac

#endif  // DOAC_PERCEPTION_FIXTURE_MODELS_H_
