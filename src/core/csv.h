// Reading the CSV logs doac writes (events.csv, summary.csv, safety.csv, ...):
// comma-separated, an optional double-quoted field with "" for a quote, one
// header line.
#ifndef DOAC_CORE_CSV_H_
#define DOAC_CORE_CSV_H_

#include <map>
#include <string>
#include <vector>

namespace doac {

// Splits one CSV line into its fields (a trailing '\r' is dropped).
std::vector<std::string> SplitCsvLine(const std::string& line);

// `s` as a number; throws doac::Error "<where>: \"s\" is not a number".
double ParseCsvNumber(const std::string& s, const std::string& where);

// A whole CSV file: the header's column names and every non-empty row.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // each padded / cut to columns.size()
  // Index of `name` in columns, or -1.
  int Column(const std::string& name) const;
  // Field `name` of row `r`; "" when the column does not exist.
  const std::string& Get(size_t r, const std::string& name) const;
};

// Reads `path`. Throws doac::Error naming the file for an unreadable or empty
// file and "path:line: ..." for a row with more fields than the header.
CsvTable ReadCsvTable(const std::string& path);

}  // namespace doac

#endif  // DOAC_CORE_CSV_H_
