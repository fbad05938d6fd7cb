#include "core/csv.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {
namespace {

std::string Scratch(const std::string& name) {
  return ::testing::TempDir() + "/csv_" + name + "_" + std::to_string(getpid()) + ".csv";
}

TEST(Csv, ReadsQuotedFieldsAcrossLinesAndNamesBadRows) {
  const std::string path = Scratch("quoted");
  WriteFileAtomic(path, "a,b,c\r\n1,\"x, \"\"y\"\"\",3\n\n2,\"two\nlines\"\n4,5,6,7\n");
  try {
    ReadCsvTable(path);
    FAIL() << "no error for the 4-field row";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":6: 4 fields"), std::string::npos) << e.what();
  }
  WriteFileAtomic(path, "a,b,c\r\n1,\"x, \"\"y\"\"\",3\n\n2,\"two\nlines\"\n");
  const CsvTable t = ReadCsvTable(path);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.Get(0, "b"), "x, \"y\"");
  EXPECT_EQ(t.Get(0, "c"), "3");
  EXPECT_EQ(t.Get(1, "b"), "two\nlines");
  EXPECT_EQ(t.Get(1, "c"), "");  // padded
  EXPECT_EQ(t.Get(1, "nope"), "");
  EXPECT_EQ(t.row_lines, (std::vector<int>{2, 4}));
  WriteFileAtomic(path, "");
  EXPECT_THROW(ReadCsvTable(path), Error);
  EXPECT_THROW(ParseCsvNumber("1x", "f:2"), Error);
  EXPECT_DOUBLE_EQ(ParseCsvNumber("-2.5", "f:2"), -2.5);
}

TEST(Csv, TellsTornRowsToReadersThatKeepThem) {
  const std::string path = Scratch("torn");
  WriteFileAtomic(path, "a,b,c\n1,2,3\n4,5\n6,7,8,9\n10,1");
  const CsvTable t = ReadCsvTable(path, /*keep_long_rows=*/true);
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(t.row_fields, (std::vector<int>{3, 2, 4, 2}));
  EXPECT_EQ(t.rows[2], (std::vector<std::string>{"6", "7", "8"}));  // cut to the header
  EXPECT_TRUE(t.last_row_cut);
  EXPECT_THROW(ReadCsvTable(path), Error);  // the 4-field row
  WriteFileAtomic(path, "a,b\n1,2\n");
  EXPECT_FALSE(ReadCsvTable(path).last_row_cut);
  WriteFileAtomic(path, "a,b\n1,2\n\n");
  EXPECT_FALSE(ReadCsvTable(path).last_row_cut);
}

}  // namespace
}  // namespace doac
