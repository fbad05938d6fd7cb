#include "perception/model_error.h"

namespace doac {
namespace {

constexpr const char* kInterpreterFailed = "The following operation failed in the TorchScript";

std::vector<std::string> Lines(const std::string& s) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start <= s.size()) {
    size_t end = s.find('\n', start);
    if (end == std::string::npos) end = s.size();
    std::string l = s.substr(start, end - start);
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(std::move(l));
    start = end + 1;
  }
  return lines;
}

}  // namespace

std::string ErrorLine(const std::string& error) {
  const std::vector<std::string> lines = Lines(error);
  if (error.rfind(kInterpreterFailed, 0) == 0) {
    // The traceback's lines are indented ("  File ...", "    x = ...") or
    // headings; the error itself ("RuntimeError: boom") is not.
    for (size_t i = lines.size(); i-- > 1;) {
      const std::string& l = lines[i];
      if (l.empty() || l[0] == ' ' || l[0] == '\t' || l[0] == '~' || l[0] == '^') continue;
      if (l.rfind("Traceback of TorchScript", 0) == 0) break;
      if (l.rfind("The above operation failed", 0) == 0) continue;
      return l;
    }
  }
  return lines.empty() ? error : lines[0];
}

std::string ModelErrorLine(const std::vector<std::string>& models, const std::string& error) {
  const std::string line = ErrorLine(error);
  std::string names;
  for (const std::string& m : models) {
    if (m.empty()) continue;
    if (line.rfind(m + ": ", 0) == 0) return line;
    names += (names.empty() ? "" : " / ") + m;
  }
  return names.empty() ? line : names + ": " + line;
}

std::string ModelErrorLine(const PerceptionOptions& p, const std::string& error) {
  return ModelErrorLine(std::vector<std::string>{p.detector_path, p.pose_path}, error);
}

}  // namespace doac
