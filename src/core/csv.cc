#include "core/csv.h"

#include <stdexcept>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

bool NextCsvRecord(const std::string& text, size_t* pos, int* lines,
                   std::vector<std::string>* fields) {
  if (*pos >= text.size()) return false;
  fields->assign(1, std::string());
  bool quoted = false;
  size_t i = *pos;
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        fields->back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++*lines;
        fields->back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields->emplace_back();
    } else if (c == '\n') {
      ++*lines;
      ++i;
      break;
    } else if (c != '\r') {
      fields->back() += c;
    }
  }
  *pos = i;
  return true;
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

CsvTable ReadCsvTable(const std::string& path, bool keep_long_rows) {
  const std::string text = ReadFile(path);
  CsvTable t;
  size_t pos = 0;
  int lines = 0;
  std::vector<std::string> f;
  while (true) {
    const int start = lines + 1;
    if (!NextCsvRecord(text, &pos, &lines, &f)) break;
    if (t.columns.empty()) {
      if (f.size() == 1 && f[0].empty()) break;  // an empty first line
      t.columns = f;
      continue;
    }
    if (f.size() == 1 && f[0].empty()) continue;
    if (f.size() > t.columns.size() && !keep_long_rows) {
      throw Error(path + ":" + std::to_string(start) + ": " + std::to_string(f.size()) +
                  " fields, the header has " + std::to_string(t.columns.size()));
    }
    t.row_fields.push_back(static_cast<int>(f.size()));
    f.resize(t.columns.size());
    t.rows.push_back(f);
    t.row_lines.push_back(start);
    t.last_row_cut = pos >= text.size() && text.back() != '\n';
  }
  if (t.columns.empty()) throw Error(path + ": empty file (no CSV header)");
  return t;
}

}  // namespace doac
