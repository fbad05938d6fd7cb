// The one line doac prints for a model that failed while it ran, in every
// command that runs models (`doac fly`, `doac trace`, replay and batch of a
// video, ...): the model file, then the line of the error that says what went
// wrong, e.g.
//
//   det.torchscript: forward failed: RuntimeError: boom
//
// instead of TorchScript's ten lines of interpreter traceback. Torch-free.
#ifndef DOAC_PERCEPTION_MODEL_ERROR_H_
#define DOAC_PERCEPTION_MODEL_ERROR_H_

#include <string>
#include <vector>

#include "perception/perceiver.h"

namespace doac {

// The line of `error` that says what went wrong: for a TorchScript
// interpreter error ("The following operation failed in the TorchScript
// interpreter.\nTraceback of TorchScript ...:\n  File ...\n    code\n
// RuntimeError: boom") the error line after the traceback, else the first
// line.
std::string ErrorLine(const std::string& error);

// ErrorLine(error) naming the model: unchanged when it already starts with
// one of `models` followed by ": " (the model runner names its file), else
// prefixed with the non-empty `models` joined by " / " (which of them failed
// is not known).
std::string ModelErrorLine(const std::vector<std::string>& models, const std::string& error);
// The same with the detector and pose model of `perception`.
std::string ModelErrorLine(const PerceptionOptions& perception, const std::string& error);

}  // namespace doac

#endif  // DOAC_PERCEPTION_MODEL_ERROR_H_
