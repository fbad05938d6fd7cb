// Exports carry the individuals `doac identify` merged (individuals.csv).
#include <filesystem>

#include "core/csv.h"
#include "core/error.h"
#include "export/export.h"

namespace doac {
namespace fs = std::filesystem;

std::map<std::string, std::string> ReadMergedIndividuals(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(path + ": no such individuals.csv file");
  const CsvTable t = ReadCsvTable(path);
  for (const char* c : {"individual", "members", "gallery_individual"}) {
    if (t.Column(c) < 0) {
      throw Error(path + ": no column \"" + c + "\" (not an individuals.csv of doac identify)");
    }
  }
  std::map<std::string, std::string> out;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const std::string where = path + ":" + std::to_string(t.row_lines[r]);
    const std::string& id = t.Get(r, "individual");
    const std::string& gallery = t.Get(r, "gallery_individual");
    if (id.empty()) throw Error(where + ": the individual is empty");
    const std::string name = gallery.empty() ? id : gallery;
    const std::string& members = t.Get(r, "members");
    size_t n = 0;
    for (size_t i = 0; i <= members.size();) {
      const size_t j = std::min(members.find(' ', i), members.size());
      if (j > i) {
        const std::string m = members.substr(i, j - i);
        if (!out.emplace(m, name).second) throw Error(where + ": member " + m + " is listed twice");
        ++n;
      }
      i = j + 1;
    }
    if (n == 0) throw Error(where + ": individual " + id + " has no members");
  }
  return out;
}

void ApplyMergedIndividuals(const std::vector<std::string>& runs, const ExportConfig& cfg,
                            std::vector<ExportCapture>* caps) {
  std::vector<std::string> files;
  if (!cfg.individuals_csv.empty()) {
    files.push_back(cfg.individuals_csv);
  } else {
    std::error_code ec;
    for (const std::string& r : runs) {
      const fs::path p = fs::path(r) / "identify" / "individuals.csv";
      if (fs::is_directory(r, ec) && fs::is_regular_file(p, ec)) files.push_back(p.string());
    }
  }
  std::map<std::string, std::string> names;
  std::map<std::string, std::string> from;  // member -> the file that named it
  for (const std::string& f : files) {
    for (const auto& [member, name] : ReadMergedIndividuals(f)) {
      const auto [it, fresh] = names.emplace(member, name);
      if (!fresh && it->second != name) {
        throw Error(f + ": member " + member + " is " + name + " here but " + it->second + " in " +
                    from[member]);
      }
      from.emplace(member, f);
    }
  }
  for (ExportCapture& c : *caps) {
    const auto it = names.find(c.individual);
    if (it == names.end()) continue;
    c.track_individual = c.individual;
    c.individual = it->second;
  }
}

}  // namespace doac
