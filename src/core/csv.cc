#include "core/csv.h"

#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

double ParseCsvNumber(const std::string& s, const std::string& where) {
  try {
    size_t n = 0;
    const double v = std::stod(s, &n);
    if (n != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::logic_error&) {
    throw Error(where + ": \"" + s + "\" is not a number");
  }
}

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i);
  }
  return -1;
}

const std::string& CsvTable::Get(size_t r, const std::string& name) const {
  static const std::string kEmpty;
  const int c = Column(name);
  return c < 0 ? kEmpty : rows[r][c];
}

CsvTable ReadCsvTable(const std::string& path) {
  std::istringstream in(ReadFile(path));
  CsvTable t;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      if (line.empty()) break;
      t.columns = SplitCsvLine(line);
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> f = SplitCsvLine(line);
    if (f.size() > t.columns.size()) {
      throw Error(path + ":" + std::to_string(line_no) + ": " + std::to_string(f.size()) +
                  " fields, the header has " + std::to_string(t.columns.size()));
    }
    f.resize(t.columns.size());
    t.rows.push_back(std::move(f));
  }
  if (t.columns.empty()) throw Error(path + ": empty file (no CSV header)");
  return t;
}

}  // namespace doac
