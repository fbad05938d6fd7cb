#include "perception/script_util.h"

#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "perception/model_error.h"

namespace doac {

std::string ShapeString(const torch::Tensor& t) {
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

torch::jit::Module PrepareOrKeep(torch::jit::Module m, const RuntimeOptions& rt,
                                 const std::string& path) {
  try {
    return PrepareForInference(m, rt);
  } catch (const c10::Error& e) {
    std::fprintf(stderr, "doac: warning: %s: cannot freeze/optimise, running as saved\n",
                 path.c_str());
    return m;
  }
}

torch::Tensor RunForward(torch::jit::Module* m, const torch::Tensor& x, const std::string& what) {
  c10::InferenceMode guard;
  c10::IValue out;
  // One line naming the model (perception/model_error.h): a `raise` inside
  // a TorchScript forward is a JITException (not a c10::Error), and both
  // carry the interpreter's traceback.
  try {
    out = m->forward({x});
  } catch (const c10::Error& e) {
    throw Error(
        ModelErrorLine(std::vector<std::string>{what},
                       what + ": forward failed: " + ErrorLine(e.what_without_backtrace())));
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(ModelErrorLine(std::vector<std::string>{what},
                               what + ": forward failed: " + ErrorLine(e.what())));
  }
  if (out.isTuple()) {
    const auto& el = out.toTupleRef().elements();
    if (!el.empty()) out = el[0];
  } else if (out.isList()) {
    const auto l = out.toList();
    if (l.size() > 0) out = l.get(0);
  }
  if (!out.isTensor()) throw Error(what + ": forward did not return a tensor");
  return out.toTensor();
}

}  // namespace doac
