// `doac identify` from run folders and image folders to its two tables, and
// every input it refuses: one message naming the file, nothing written.
#include "identify/identify.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "export/export.h"
#include "identify/test_photos.h"
#include "media/capture_writer.h"
#include "perception/fixture_models.h"

namespace doac {
namespace {
namespace fs = std::filesystem;
using test::GiraffeBoxes;
using test::HerdPhoto;

std::string Scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path p = fs::path(::testing::TempDir()) /
                     (std::string("identify_") + info->name() + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// One capture: giraffe `g` seen at `deg` degrees, `scale`, as track `track`.
struct Shot {
  int giraffe = 0, track = 1;
  double deg = 0, scale = 1;
};

// A run folder as replay, sim and fly write it, through the real writer:
// each frame is the giraffe with background around it, the box on it.
void WriteRun(const std::string& dir, const std::string& mission, const std::vector<Shot>& shots) {
  CaptureWriterOptions o;
  o.dir = dir + "/captures";
  CaptureWriter w(o);
  int64_t frame = 0;
  for (const Shot& s : shots) {
    const cv::Rect b = GiraffeBoxes()[s.giraffe];
    const cv::Rect around(b.x - b.width / 2, b.y - b.height / 2, b.width * 2, b.height * 2);
    cv::Mat img = test::Viewed(HerdPhoto(), around, s.deg, s.scale);
    CaptureRecord r;
    r.source = "flight.mp4";
    r.profile = "orbit";
    r.frame_idx = ++frame;
    r.reason = "abs_500x500";
    const float cx = img.cols / 2.f, cy = img.rows / 2.f;
    const float hw = b.width * s.scale / 2.f, hh = b.height * s.scale / 2.f;
    r.box = Box{cx - hw, cy - hh, cx + hw, cy + hh};
    r.conf = 0.9f;
    r.cls_name = "giraffe";
    r.track_id = s.track;
    r.pose = Pose::kLeft;
    r.flank = Pose::kLeft;
    r.frame_width = img.cols;
    r.frame_height = img.rows;
    r.mission_id = mission;
    w.Write(r, img);
  }
}

void WriteImage(const std::string& path, const cv::Mat& img) {
  fs::create_directories(fs::path(path).parent_path());
  ASSERT_TRUE(cv::imwrite(path, img)) << path;
}

// A gallery folder of named crops: giraffe 0 and giraffe 2 (not 1).
std::string WriteGallery(const std::string& dir) {
  const std::string g = dir + "/gallery";
  WriteImage(g + "/tall-one_left_a.jpg", test::Viewed(HerdPhoto(), GiraffeBoxes()[0], -5, 1.2));
  WriteImage(g + "/bush-two_left_a.jpg", HerdPhoto()(GiraffeBoxes()[2]));
  return g;
}

std::string Field(const CsvTable& t, size_t row, const std::string& col) { return t.Get(row, col); }

TEST(IdentifyTest, FlightToIndividualsMergesTrackIdsAndTiesThemToTheGallery) {
  DOAC_NEED_HERD_PHOTO();
  const std::string dir = Scratch();
  // Track 1 and track 4 are the same giraffe (a track loss), track 2 is a
  // giraffe the gallery does not know.
  WriteRun(dir + "/run", "m", {{0, 1, 0, 1}, {0, 1, 6, 1.1}, {1, 2, 0, 1}, {0, 4, -8, 0.9}});
  const std::string gallery = WriteGallery(dir);
  const IdentifyResult r =
      IdentifyPhotos(ReadQueryPhotos({dir + "/run"}), ReadGalleryPhotos(gallery), IdentifyConfig{});
  WriteIdentifyResult(r, dir + "/out");

  const CsvTable inds = ReadCsvTable(dir + "/out/individuals.csv");
  ASSERT_EQ(inds.rows.size(), 2u) << ReadFile(dir + "/out/individuals.csv");
  EXPECT_EQ(Field(inds, 0, "individual"), "m/1");
  EXPECT_EQ(Field(inds, 0, "members"), "m/1 m/4");
  EXPECT_EQ(Field(inds, 0, "photos"), "3");
  EXPECT_EQ(Field(inds, 0, "gallery_individual"), "tall-one");
  EXPECT_EQ(Field(inds, 0, "supporting_photos"), "3");
  EXPECT_GT(ParseCsvNumber(Field(inds, 0, "score"), "score"), 0.9);
  EXPECT_EQ(Field(inds, 1, "members"), "m/2");
  EXPECT_EQ(Field(inds, 1, "gallery_individual"), "");

  const CsvTable m = ReadCsvTable(dir + "/out/matches.csv");
  int rank1 = 0;
  for (size_t i = 0; i < m.rows.size(); ++i) {
    if (Field(m, i, "rank") != "1") continue;
    ++rank1;
    const bool known = Field(m, i, "query_individual") != "m/2";
    EXPECT_EQ(Field(m, i, "verified"), known ? "1" : "0") << Field(m, i, "query_capture");
    if (known) {
      EXPECT_EQ(Field(m, i, "gallery_individual"), "tall-one");
    }
    EXPECT_EQ(Field(m, i, "flank"), "left");
  }
  EXPECT_EQ(rank1, 4);
}

// Runs `f`; expects a doac::Error whose one-line message holds `needle`, and
// no output folder.
template <typename F>
void ExpectRefused(F f, const std::string& needle, const std::string& out) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one naming " << needle;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(out));
}

void IdentifyAll(const std::vector<std::string>& q, const std::string& g, const std::string& out) {
  const std::vector<Photo> gallery = ReadGalleryPhotos(g);
  const std::vector<Photo> queries = ReadQueryPhotos(q);
  WriteIdentifyResult(IdentifyPhotos(queries, gallery, IdentifyConfig{}), out);
}

TEST(IdentifyTest, RefusesAGalleryWithoutImages) {
  const std::string dir = Scratch();
  fs::create_directories(dir + "/empty");
  WriteImage(dir + "/q/a.jpg", cv::Mat(64, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  ExpectRefused([&] { IdentifyAll({dir + "/q"}, dir + "/empty", dir + "/out"); },
                dir + "/empty: no gallery", dir + "/out");
}

TEST(IdentifyTest, RefusesAQueryWithoutCaptures) {
  DOAC_NEED_HERD_PHOTO();
  const std::string dir = Scratch();
  const std::string g = WriteGallery(dir);
  fs::create_directories(dir + "/run/captures");
  ExpectRefused([&] { IdentifyAll({dir + "/run"}, g, dir + "/out"); }, dir + "/run: no captures",
                dir + "/out");
}

TEST(IdentifyTest, RefusesADamagedImageNamingIt) {
  DOAC_NEED_HERD_PHOTO();
  const std::string dir = Scratch();
  const std::string g = WriteGallery(dir);
  WriteFileAtomic(g + "/cut-off_left_1.jpg", "\xff\xd8\xff\xe0 not really a jpeg");
  WriteRun(dir + "/run", "m", {{0, 1, 0, 1}});
  ExpectRefused([&] { IdentifyAll({dir + "/run"}, g, dir + "/out"); },
                g + "/cut-off_left_1.jpg: cannot decode", dir + "/out");
}

TEST(IdentifyTest, RefusesADamagedRecordNamingIt) {
  DOAC_NEED_HERD_PHOTO();
  const std::string dir = Scratch();
  const std::string g = WriteGallery(dir);
  WriteRun(dir + "/run", "m", {{0, 1, 0, 1}});
  WriteFileAtomic(dir + "/run/captures/capture_000009_id9.json", "{\"frame\": 9, \"box\": ");
  ExpectRefused([&] { IdentifyAll({dir + "/run"}, g, dir + "/out"); },
                dir + "/run/captures/capture_000009_id9.json: not valid JSON", dir + "/out");
}

TEST(IdentifyTest, RefusesAGalleryImageWithoutIndividualAndFlank) {
  const std::string dir = Scratch();
  WriteImage(dir + "/g/zebra.jpg", cv::Mat(64, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  ExpectRefused([&] { ReadGalleryPhotos(dir + "/g"); }, dir + "/g/zebra.jpg: a gallery image",
                dir + "/out");
}

TEST(IdentifyTest, RefusesAnOutputFolderThatHoldsSomething) {
  const std::string dir = Scratch();
  WriteImage(dir + "/out/keep.txt.jpg", cv::Mat(8, 8, CV_8UC3));
  IdentifyResult r;
  EXPECT_THROW(WriteIdentifyResult(r, dir + "/out"), Error);
  EXPECT_TRUE(fs::exists(dir + "/out/keep.txt.jpg"));
  EXPECT_FALSE(fs::exists(dir + "/out/matches.csv"));
}

TEST(IdentifyTest, PhotoNamesGiveIndividualAndFlank) {
  std::string ind;
  FlankGroup f = FlankGroup::kAny;
  ASSERT_TRUE(ParsePhotoName("zebra_7_front-left_003", &ind, &f));
  EXPECT_EQ(ind, "zebra_7");
  EXPECT_EQ(f, FlankGroup::kLeft);
  ASSERT_TRUE(ParsePhotoName("Z9_right_x", &ind, &f));
  EXPECT_EQ(ind, "Z9");
  EXPECT_EQ(f, FlankGroup::kRight);
  EXPECT_FALSE(ParsePhotoName("zebra", &ind, &f));
  EXPECT_FALSE(ParsePhotoName("_left_1", &ind, &f));
}

// --- --model: an embedding model instead of keypoints ----------------------

// A flat colour with a little noise (BGR), as a crop.
cv::Mat Colour(cv::Scalar bgr, int seed) {
  cv::Mat img(120, 160, CV_8UC3, bgr), noise(120, 160, CV_8UC3);
  cv::theRNG().state = seed;
  cv::randu(noise, 0, 20);
  return img + noise;
}

TEST(IdentifyTest, AnEmbeddingModelMatchesByCosineWithinTheFlankAndMergesQueries) {
  const std::string dir = Scratch();
  WriteColourEmbedder(dir + "/colour.torchscript");
  const std::string g = dir + "/gallery", q = dir + "/queries";
  WriteImage(g + "/red-one_left_a.jpg", Colour({30, 30, 200}, 1));
  WriteImage(g + "/green-two_left_a.jpg", Colour({30, 200, 30}, 2));
  WriteImage(g + "/blue-three_right_a.jpg", Colour({200, 30, 30}, 3));
  WriteImage(q + "/q1_left_a.jpg", Colour({40, 40, 190}, 4));  // red
  WriteImage(q + "/q2_left_a.jpg", Colour({190, 40, 40}, 5));  // blue, but a left flank
  WriteImage(q + "/q3_left_b.jpg", Colour({35, 45, 210}, 6));  // red again
  IdentifyConfig cfg;
  cfg.embedding.model = dir + "/colour.torchscript";
  const IdentifyResult r = IdentifyPhotos(ReadQueryPhotos({q}), ReadGalleryPhotos(g), cfg);
  std::map<std::string, const MatchRow*> rank1;
  for (const MatchRow& m : r.matches) {
    if (m.rank == 1) rank1[m.query_individual] = &m;
    EXPECT_NE(m.match.individual, "blue-three");  // a right flank, never compared
  }
  ASSERT_EQ(rank1.size(), 3u);
  EXPECT_EQ(rank1["q1"]->match.individual, "red-one");
  EXPECT_TRUE(rank1["q1"]->match.verified);
  EXPECT_GT(rank1["q1"]->match.score, 0.9);
  EXPECT_FALSE(rank1["q2"]->match.verified);
  WriteIdentifyResult(r, dir + "/out");
  // individuals.csv as `doac export` reads it: q1 and q3 are one animal,
  // red-one of the gallery; q2 is nobody known.
  const std::map<std::string, std::string> names =
      ReadMergedIndividuals(dir + "/out/individuals.csv");
  EXPECT_EQ(names.at("q1"), "red-one");
  EXPECT_EQ(names.at("q3"), "red-one");
  EXPECT_EQ(names.at("q2"), "q2");
}

TEST(IdentifyTest, RefusesAModelThatIsNotAnEmbeddingModelNamingIt) {
  const std::string dir = Scratch();
  const std::string g = WriteGallery(dir);
  std::ofstream(dir + "/junk.torchscript") << "not a model";
  WriteColourEmbedder(dir + "/shape.torchscript", 32, 3);
  for (const std::string& m :
       {dir + "/junk.torchscript", dir + "/shape.torchscript", dir + "/missing.torchscript"}) {
    IdentifyConfig cfg;
    cfg.embedding.model = m;
    try {
      IdentifyPhotos(ReadGalleryPhotos(g), ReadGalleryPhotos(g), cfg);
      ADD_FAILURE() << m;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(m, 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace doac
