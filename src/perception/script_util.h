// Small helpers for running TorchScript modules (internal, pulls in torch).
#ifndef DOAC_PERCEPTION_SCRIPT_UTIL_H_
#define DOAC_PERCEPTION_SCRIPT_UTIL_H_

#include <torch/script.h>

#include <string>

#include "perception/runtime.h"

namespace doac {

// "[1, 84, 8400]".
std::string ShapeString(const torch::Tensor& t);

// PrepareForInference, falling back to the unfrozen module (with a warning
// naming `path`) when freezing fails for an unusual module.
torch::jit::Module PrepareOrKeep(torch::jit::Module m, const RuntimeOptions& rt,
                                 const std::string& path);

// Runs forward(x) in inference mode. A tuple/list output yields its first
// element (some exports return (y, features)). Throws doac::Error
// "<what>: forward failed: <the error's line>" (one line, ModelErrorLine) for
// a module that fails, raises or returns no tensor.
torch::Tensor RunForward(torch::jit::Module* m, const torch::Tensor& x, const std::string& what);

}  // namespace doac

#endif  // DOAC_PERCEPTION_SCRIPT_UTIL_H_
