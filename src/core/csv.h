// Reading the CSV logs doac writes (events.csv, summary.csv, safety.csv, ...):
// RFC 4180 records (a double-quoted field may hold commas, quotes as "" and
// newlines), one header line. CsvField quotes a field for writing them.
#ifndef DOAC_CORE_CSV_H_
#define DOAC_CORE_CSV_H_

#include <string>
#include <vector>

namespace doac {

// One CSV record from `text` at `*pos`. Advances *pos past the record and
// counts the newlines it crossed in *lines ('\r' is dropped). False at the
// end of the text.
bool NextCsvRecord(const std::string& text, size_t* pos, int* lines,
                   std::vector<std::string>* fields);

// `s` as one RFC 4180 field: unchanged, or double-quoted (quotes doubled) when
// it holds a comma, a quote or a newline.
std::string CsvField(const std::string& s);

// `s` as a number; throws doac::Error "<where>: \"s\" is not a number".
double ParseCsvNumber(const std::string& s, const std::string& where);

// A whole CSV file: the header's column names and every non-empty row.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // each padded to columns.size()
  std::vector<int> row_lines;                  // the file line each row starts on
  std::vector<int> row_fields;                 // the fields each row had before padding
  // The last row has no line end: the write of a log that keeps whole lines
  // (LineWriter) was cut mid-row, by a crash or a full disk.
  bool last_row_cut = false;
  // Index of `name` in columns, or -1.
  int Column(const std::string& name) const;
  // Field `name` of row `r`; "" when the column does not exist.
  const std::string& Get(size_t r, const std::string& name) const;
};

// Reads `path`. Throws doac::Error naming the file for an unreadable or empty
// file and "path:line: ..." for a row with more fields than the header,
// unless `keep_long_rows`: then such a row is kept, cut to the header's
// columns (row_fields tells), for a reader that reports torn rows itself.
CsvTable ReadCsvTable(const std::string& path, bool keep_long_rows = false);

}  // namespace doac

#endif  // DOAC_CORE_CSV_H_
