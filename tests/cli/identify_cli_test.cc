// `doac identify` as a user meets it: an empty gallery, a query without
// captures and a damaged image are refused with one line naming the file,
// and no output folder is left behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "tests/cli/run_doac.h"

namespace doac::testing {
namespace {
namespace fs = std::filesystem;

std::string Scratch() {
  const std::string dir = ::testing::TempDir() + "/cli_identify_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                          std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Refused: a non-zero exit that is not a crash, one line of message holding
// `want`, no output folder.
void ExpectRefused(const std::string& args, const std::string& want, const std::string& out) {
  const RunResult r = RunDoac(args, 30);
  EXPECT_NE(r.status, 0) << args << "\n" << r.output;
  EXPECT_LT(r.status, 124) << args << " crashed or ran on\n" << r.output;
  EXPECT_NE(r.output.find(want), std::string::npos) << args << "\n" << r.output;
  std::string line;  // the line that says it
  for (size_t s = 0, e = 0; s < r.output.size(); s = e + 1) {
    e = std::min(r.output.find('\n', s), r.output.size());
    if (r.output.substr(s, e - s).find(want) != std::string::npos) line = r.output.substr(s, e - s);
  }
  EXPECT_FALSE(line.empty()) << r.output;
  EXPECT_FALSE(fs::exists(out)) << out;
}

TEST(IdentifyCliTest, RefusesAGalleryWithoutImages) {
  const std::string d = Scratch();
  fs::create_directories(d + "/gallery");
  fs::create_directories(d + "/run/captures");
  ExpectRefused("identify " + d + "/run --gallery " + d + "/gallery --out " + d + "/out",
                d + "/gallery: no gallery photos", d + "/out");
}

TEST(IdentifyCliTest, RefusesAQueryWithoutCaptures) {
  const std::string d = Scratch();
  WriteFileAtomic(d + "/gallery/zebra-1_left_a.jpg", "not decoded before the query is read");
  fs::create_directories(d + "/run/captures");
  ExpectRefused("identify " + d + "/run --gallery " + d + "/gallery --out " + d + "/out",
                d + "/run: no captures", d + "/out");
}

TEST(IdentifyCliTest, RefusesADamagedImageNamingIt) {
  const std::string d = Scratch();
  WriteFileAtomic(d + "/gallery/zebra-1_left_a.jpg", "\xff\xd8\xff\xe0 cut off");
  WriteFileAtomic(d + "/photos/unknown.jpg", "\xff\xd8\xff\xe0 cut off too");
  ExpectRefused("identify " + d + "/photos --gallery " + d + "/gallery --out " + d + "/out",
                d + "/gallery/zebra-1_left_a.jpg: cannot decode the image", d + "/out");
}

TEST(IdentifyCliTest, RefusesADamagedRecordNamingIt) {
  const std::string d = Scratch();
  WriteFileAtomic(d + "/gallery/zebra-1_left_a.jpg", "x");
  WriteFileAtomic(d + "/run/captures/capture_000001_id1.json", "{\"frame\": 1,");
  ExpectRefused("identify " + d + "/run --gallery " + d + "/gallery --out " + d + "/out",
                d + "/run/captures/capture_000001_id1.json: not valid JSON", d + "/out");
}

TEST(IdentifyCliTest, RefusesAModelThatIsNotTorchScriptNamingIt) {
  const std::string d = Scratch();
  WriteFileAtomic(d + "/gallery/zebra-1_left_a.jpg", "not decoded before the model loads");
  WriteFileAtomic(d + "/photos/q_left_a.jpg", "nor this");
  WriteFileAtomic(d + "/m.torchscript", "not a model");
  ExpectRefused("identify " + d + "/photos --gallery " + d + "/gallery --out " + d +
                    "/out --model " + d + "/m.torchscript",
                d + "/m.torchscript: ", d + "/out");
  ExpectRefused("identify " + d + "/photos --gallery " + d + "/gallery --out " + d +
                    "/out --min-similarity 2",
                "--min-similarity 2", d + "/out");
}

TEST(IdentifyCliTest, ExportRefusesABadIndividualsTableNamingIt) {
  const std::string d = Scratch();
  fs::create_directories(d + "/run/captures");
  WriteFileAtomic(d + "/ind.csv", "individual,photos\nm1/1,2\n");
  ExpectRefused(
      "export " + d + "/run --to coco --out " + d + "/out --individuals " + d + "/ind.csv",
      d + "/ind.csv: no column \"members\"", d + "/out");
  ExpectRefused(
      "export " + d + "/run --to coco --out " + d + "/out --individuals " + d + "/none.csv",
      d + "/none.csv: no such individuals.csv file", d + "/out");
}

}  // namespace
}  // namespace doac::testing
