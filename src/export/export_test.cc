#include "export/export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "export/uuid.h"
#include "media/capture_writer.h"

namespace doac {
namespace {
namespace fs = std::filesystem;

std::string Scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path p = fs::path(::testing::TempDir()) /
                     (std::string("export_") + info->name() + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

Json Load(const fs::path& p) { return Json::parse(ReadFile(p.string())); }

// One capture of a 320x240 frame.
struct Shot {
  int track = 1;
  Pose pose = Pose::kLeft;
  double score = 0.5;
  Box box{10.4f, 20.6f, 200.2f, 180.5f};
  float conf = 0.8f;
  bool with_image = true;
  bool with_animal = true;
};

// A run folder as replay, sim and fly write it: <dir>/captures/*.json.
void WriteRun(const std::string& dir, const std::string& mission, const std::vector<Shot>& shots,
              const std::string& cls = "plains_zebra") {
  CaptureWriterOptions o;
  o.dir = dir + "/captures";
  CaptureWriter w(o);
  int64_t frame = 0;
  for (const Shot& s : shots) {
    CaptureRecord r;
    r.source = "test.mp4";
    r.profile = "orbit";
    r.frame_idx = ++frame;
    r.reason = "abs_500x500";
    r.box = s.box;
    r.conf = s.conf;
    r.cls_name = cls;
    r.track_id = s.track;
    r.pose = s.pose;
    PoseProbs p{};
    p[static_cast<int>(s.pose)] = 0.9f;
    r.probs = p;
    r.frame_width = 320;
    r.frame_height = 240;
    Telemetry tel;
    tel.has_gps = true;
    tel.lat_deg = 0.29;
    tel.lon_deg = 36.9;
    tel.alt_rel_m = 15;
    r.telemetry = tel;
    r.mission_id = mission;
    r.flank = s.pose;
    QualityScore q;
    q.score = s.score;
    r.quality = q;
    if (s.with_animal) r.animal = AnimalFix{0.2901 + 1e-5 * s.track, 36.9002, 2.0, 20};
    r.time_utc = "2026-12-16T14:05:09Z";
    r.detector = "yolo11m-mmla 1.0";
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(40 * s.track % 255, 120, 200));
    w.Write(r, s.with_image ? img : cv::Mat());
  }
  w.Flush();
}

ExportConfig Cfg() { return ExportConfigFromConfig(Json::object()); }

// --- An independent check of Wildbook submission rows ----------------------

const std::regex kFileName("^[A-Za-z0-9][A-Za-z0-9._-]{0,123}\\.jpg$");
const std::regex kSlot("^Encounter\\.mediaAsset([0-9]+)(\\.(bbox|iaClass|viewpoint|bboxSource))?$");
const std::regex kQuality("^Encounter\\.quality([0-9]+)$");
const std::set<std::string> kSighting = {"Encounter.genus",
                                         "Encounter.specificEpithet",
                                         "Encounter.year",
                                         "Encounter.month",
                                         "Encounter.day",
                                         "Encounter.hour",
                                         "Encounter.minutes",
                                         "Encounter.locationID",
                                         "Encounter.decimalLatitude",
                                         "Encounter.decimalLongitude",
                                         "Encounter.sightingID"};
const std::set<std::string> kViewpoints = {"front", "frontright", "right", "backright",
                                           "back",  "backleft",   "left",  "frontleft"};

// Checks one field map against every rule of the format; returns the photo
// names with their boxes.
std::vector<std::pair<std::string, std::string>> CheckFields(const Json& fields,
                                                             const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> photos;
  std::map<int, std::set<std::string>> slots;
  for (auto it = fields.begin(); it != fields.end(); ++it) {
    const std::string k = it.key();
    std::smatch m;
    if (kSighting.count(k)) continue;
    if (std::regex_match(k, m, kSlot)) {
      slots[std::stoi(m[1])].insert(m[3].str());
    } else if (std::regex_match(k, m, kQuality)) {
      slots[std::stoi(m[1])].insert("quality");
      EXPECT_TRUE(it.value().is_number()) << k;
    } else {
      ADD_FAILURE() << "unknown field " << k;
    }
  }
  for (const auto& [n, parts] : slots) {
    const std::string s = "Encounter.mediaAsset" + std::to_string(n);
    // Every photo carries a box, a class, a viewpoint, a source and a score.
    EXPECT_EQ(parts,
              (std::set<std::string>{"", "bbox", "iaClass", "viewpoint", "bboxSource", "quality"}))
        << s;
    const std::string name = fields[s].get<std::string>();
    EXPECT_TRUE(std::regex_match(name, kFileName)) << name;
    EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
    EXPECT_TRUE(kViewpoints.count(fields[s + ".viewpoint"].get<std::string>()));
    EXPECT_LE(fields[s + ".bboxSource"].get<std::string>().size(), 128u);
    const std::string bbox = fields[s + ".bbox"].get<std::string>();
    int x, y, w, h;
    char tail;
    EXPECT_EQ(std::sscanf(bbox.c_str(), "%d,%d,%d,%d%c", &x, &y, &w, &h, &tail), 4) << bbox;
    EXPECT_TRUE(x >= 0 && y >= 0 && w > 0 && h > 0 && x + w <= 320 && y + h <= 240) << bbox;
    photos.emplace_back(name, bbox);
  }
  EXPECT_TRUE(fields.contains("Encounter.genus"));
  EXPECT_TRUE(fields.contains("Encounter.sightingID"));
  return photos;
}

TEST(Export, WildbookRowsFollowEveryRule) {
  const std::string d = Scratch();
  WriteRun(d + "/run", "m1",
           {{1, Pose::kLeft, 0.9}, {1, Pose::kRight, 0.8}, {2, Pose::kFrontLeft, 0.7}});
  ExportConfig cfg = Cfg();
  cfg.location_id = "Mpala";
  const ExportSummary s = Export({d + "/run"}, ExportFormat::kWildbook, cfg, d + "/out");
  EXPECT_EQ(s.captures_read, 3);
  EXPECT_EQ(s.encounters, 2);
  ASSERT_EQ(s.files, std::vector<std::string>{"wildbook-rows-0001.json"});
  const Json j = Load(d + "/out/wildbook-rows-0001.json");
  ASSERT_TRUE(j["rows"].is_array());
  ASSERT_EQ(j["rows"].size(), 2u);
  std::set<std::string> boxes;
  for (const Json& row : j["rows"]) {
    EXPECT_TRUE(row["clientRowId"].is_string());
    for (const auto& [name, bbox] : CheckFields(row["fields"], d + "/out")) {
      EXPECT_TRUE(boxes.insert(name + "#" + bbox).second) << "duplicate box";
    }
  }
  // Both flanks of individual 1 in one row; individual 2 alone.
  const Json& f = j["rows"][0]["fields"].contains("Encounter.mediaAsset1") ? j["rows"][0]["fields"]
                                                                           : j["rows"][1]["fields"];
  EXPECT_EQ(f["Encounter.mediaAsset0.viewpoint"], "left");
  EXPECT_EQ(f["Encounter.mediaAsset1.viewpoint"], "right");
  EXPECT_EQ(f["Encounter.genus"], "Equus");
  EXPECT_EQ(f["Encounter.specificEpithet"], "quagga");
  EXPECT_EQ(f["Encounter.mediaAsset0.iaClass"], "zebra_plains");
  EXPECT_EQ(f["Encounter.mediaAsset0.bboxSource"], "yolo11m-mmla 1.0");
  EXPECT_EQ(f["Encounter.locationID"], "Mpala");
  EXPECT_EQ(f["Encounter.year"], 2026);
  EXPECT_EQ(f["Encounter.month"], 12);
  EXPECT_EQ(f["Encounter.day"], 16);
  EXPECT_EQ(f["Encounter.hour"], 14);
  EXPECT_EQ(f["Encounter.minutes"], 5);
  // The animal's position, not the drone's.
  EXPECT_NEAR(f["Encounter.decimalLatitude"].get<double>(), 0.29011, 1e-9);
  EXPECT_NEAR(f["Encounter.decimalLongitude"].get<double>(), 36.9002, 1e-9);
  // Left and top down, right and bottom up: 10.4 -> 10, 200.2 -> 201.
  EXPECT_EQ(f["Encounter.mediaAsset0.bbox"], "10,20,191,161");
  EXPECT_NEAR(f["Encounter.quality0"].get<double>(), 0.8, 1e-6);
  // One sighting per mission.
  EXPECT_EQ(j["rows"][0]["fields"]["Encounter.sightingID"],
            j["rows"][1]["fields"]["Encounter.sightingID"]);
}

TEST(Export, BestFramesPerIndividualAndFlank) {
  const std::string d = Scratch();
  WriteRun(d + "/run", "m",
           {{1, Pose::kLeft, 0.2},
            {1, Pose::kLeft, 0.9},
            {1, Pose::kLeft, 0.5},
            {1, Pose::kLeft, 0.7},
            {1, Pose::kRight, 0.1},
            {2, Pose::kLeft, 0.3}});
  const auto best = BestPerFlank(ReadCaptures({d + "/run"}), 3);
  std::multiset<double> left1;
  int right1 = 0, left2 = 0;
  for (const ExportCapture& c : best) {
    if (c.individual == "m/1" && c.flank == Pose::kLeft) left1.insert(c.score);
    if (c.individual == "m/1" && c.flank == Pose::kRight) ++right1;
    if (c.individual == "m/2") ++left2;
  }
  EXPECT_EQ(left1, (std::multiset<double>{0.5, 0.7, 0.9}));  // 0.2 dropped
  EXPECT_EQ(right1, 1);
  EXPECT_EQ(left2, 1);
}

TEST(Export, CocoFollowsWildbooksSchema) {
  const std::string d = Scratch();
  WriteRun(d + "/run", "m1", {{1, Pose::kLeft, 0.9}, {2, Pose::kBackRight, 0.6}});
  Export({d + "/run"}, ExportFormat::kCoco, Cfg(), d + "/out");
  const Json j = Load(d + "/out/annotations.json");
  ASSERT_EQ(j["images"].size(), 2u);
  ASSERT_EQ(j["annotations"].size(), 2u);
  ASSERT_EQ(j["categories"].size(), 1u);
  EXPECT_EQ(j["categories"][0]["name"], "zebra_plains");
  const std::regex v5("^[0-9a-f]{8}-[0-9a-f]{4}-5[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}$");
  std::map<int, Json> images;
  for (const Json& im : j["images"]) {
    for (const char* k : {"id", "file_name", "width", "height", "uuid", "date_captured",
                          "gps_lat_captured", "gps_lon_captured"}) {
      EXPECT_TRUE(im.contains(k)) << k;
    }
    EXPECT_TRUE(std::regex_match(im["uuid"].get<std::string>(), v5));
    EXPECT_TRUE(fs::is_regular_file(d + "/out/images/" + im["file_name"].get<std::string>()));
    EXPECT_EQ(im["width"], 320);
    EXPECT_EQ(im["date_captured"], "2026-12-16 14:05:09");
    EXPECT_DOUBLE_EQ(im["gps_lat_captured"].get<double>(), 0.29);  // the drone's
    images[im["id"].get<int>()] = im;
  }
  for (const Json& a : j["annotations"]) {
    for (const char* k : {"id", "image_id", "category_id", "bbox", "area", "segmentation",
                          "iscrowd", "uuid", "viewpoint", "theta", "individual_ids", "tracking_id",
                          "pose_probabilities", "quality", "capture_reason"}) {
      EXPECT_TRUE(a.contains(k)) << k;
    }
    EXPECT_TRUE(images.count(a["image_id"].get<int>()));
    const Json& b = a["bbox"];
    ASSERT_EQ(b.size(), 4u);
    const int x = b[0], y = b[1], w = b[2], h = b[3];
    EXPECT_EQ(a["area"], w * h);
    EXPECT_EQ(a["segmentation"], Json::array({{x, y, x + w, y, x + w, y + h, x, y + h}}));
    EXPECT_EQ(a["iscrowd"], 0);
    EXPECT_TRUE(kViewpoints.count(a["viewpoint"].get<std::string>()));
    EXPECT_TRUE(std::regex_match(a["uuid"].get<std::string>(), v5));
    EXPECT_EQ(a["individual_ids"].size(), 1u);
    EXPECT_EQ(a["capture_reason"], "abs_500x500");
    EXPECT_TRUE(a["pose_probabilities"].is_object());
  }
  EXPECT_EQ(j["annotations"][1]["viewpoint"], "backright");
  EXPECT_EQ(j["annotations"][0]["tracking_id"], "m1/1");
}

TEST(Export, LcaTableHasTheTrackingIds) {
  const std::string d = Scratch();
  WriteRun(d + "/run", "m1", {{4, Pose::kRight, 0.25}});
  Export({d + "/run"}, ExportFormat::kLca, Cfg(), d + "/out");
  std::istringstream in(ReadFile(d + "/out/annotations.csv"));
  std::string header, row, extra;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header, "uuid,tracking_id,viewpoint,file_name,bbox_x,bbox_y,bbox_w,bbox_h,quality");
  std::vector<std::string> cells;
  std::stringstream rs(row);
  for (std::string c; std::getline(rs, c, ',');) cells.push_back(c);
  ASSERT_EQ(cells.size(), 9u);
  EXPECT_EQ(cells[1], "m1/4");
  EXPECT_EQ(cells[2], "right");
  EXPECT_TRUE(fs::is_regular_file(d + "/out/images/" + cells[3]));
  EXPECT_EQ(cells[4] + "," + cells[5] + "," + cells[6] + "," + cells[7], "10,20,191,161");
  EXPECT_EQ(cells[8], "0.250000");
}

// 203 individuals: two files of each kind (200 + 3), read back independently.
TEST(Export, AtMost200PerFileAndXlsxReadsBackWithOpenpyxl) {
  const std::string d = Scratch();
  std::vector<Shot> shots;
  for (int i = 0; i < 203; ++i) shots.push_back({i + 1, i % 2 ? Pose::kLeft : Pose::kRight, 0.5});
  WriteRun(d + "/run", "m1", shots);
  const ExportSummary x = Export({d + "/run"}, ExportFormat::kWildbookXlsx, Cfg(), d + "/xlsx");
  const ExportSummary r = Export({d + "/run"}, ExportFormat::kWildbook, Cfg(), d + "/rows");
  ASSERT_EQ(x.files.size(), 2u);
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_EQ(Load(d + "/rows/" + r.files[0])["rows"].size(), 200u);
  EXPECT_EQ(Load(d + "/rows/" + r.files[1])["rows"].size(), 3u);
  const std::string script = std::string(DOAC_SOURCE_DIR) + "/src/export/testdata/read_xlsx.py";
  const std::string out = d + "/xlsx.json";
  // Debian's interpreter, which python3-openpyxl installs into (a python3
  // earlier on PATH, e.g. pyenv's, does not see it).
  const std::string py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = py + " " + script + " " + d + "/xlsx/" + x.files[0] + " " + d + "/xlsx/" +
                          x.files[1] + " > " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "needs python3-openpyxl (scripts/setup.sh)";
  const Json sheets = Json::parse(ReadFile(out));
  const Json a = sheets[d + "/xlsx/" + x.files[0]], b = sheets[d + "/xlsx/" + x.files[1]];
  ASSERT_EQ(a.size(), 200u);  // encounters per sheet file
  ASSERT_EQ(b.size(), 3u);
  // The same columns and values as the submission rows.
  std::vector<Json> rows;
  for (const std::string& f : r.files) {
    const Json part = Load(d + "/rows/" + f);
    for (const Json& row : part["rows"]) rows.push_back(row["fields"]);
  }
  ASSERT_EQ(rows.size(), 203u);
  for (size_t i = 0; i < 203; ++i) {
    const Json& got = i < 200 ? a[i] : b[i - 200];
    CheckFields(got, d + "/xlsx");
    ASSERT_EQ(got.size(), rows[i].size()) << i;
    for (auto it = rows[i].begin(); it != rows[i].end(); ++it) {
      if (it.value().is_number()) {
        EXPECT_NEAR(got[it.key()].get<double>(), it.value().get<double>(), 1e-9) << it.key();
      } else {
        EXPECT_EQ(got[it.key()], it.value()) << it.key();
      }
    }
  }
}

TEST(Export, IdsAreStableAcrossExports) {
  const std::string d = Scratch();
  WriteRun(d + "/run", "m1", {{1, Pose::kLeft, 0.9}});
  Export({d + "/run"}, ExportFormat::kCoco, Cfg(), d + "/a");
  Export({d + "/run", d + "/run"}, ExportFormat::kCoco, Cfg(), d + "/b");  // named twice
  const Json a = Load(d + "/a/annotations.json"), b = Load(d + "/b/annotations.json");
  EXPECT_EQ(a, b);
  EXPECT_EQ(a["annotations"].size(), 1u);
}

TEST(Export, UuidV5MatchesRfc4122) {
  // Python: uuid.uuid5(uuid.NAMESPACE_DNS, "python.org").
  const Uuid dns = ParseUuid("6ba7b810-9dad-11d1-80b4-00c04fd430c8");
  EXPECT_EQ(UuidString(UuidV5(dns, "python.org")), "886313e1-3b8a-5372-9b90-0c9aee199e5d");
  // uuid.uuid5(uuid.uuid5(uuid.NAMESPACE_URL, "https://doac/export"), "run/capture_000001")
  EXPECT_EQ(DoacUuid("run/capture_000001"), "e69a4360-2633-58de-a706-c71bd3ad2885");
  EXPECT_THROW(ParseUuid("not-a-uuid"), Error);
}

TEST(Export, BoxRoundingAndNames) {
  const PixelBox b = WholePixels(Box{-3.2f, 5.9f, 100.01f, 300.f}, 320, 240);
  EXPECT_EQ(b.Text(), "0,5,101,235");  // clamped to the image
  EXPECT_TRUE(WholePixels(Box{400, 10, 500, 20}, 320, 240).empty());
  EXPECT_TRUE(IsValidExportFileName("a.jpg"));
  EXPECT_FALSE(IsValidExportFileName("_a.jpg"));
  EXPECT_FALSE(IsValidExportFileName("a b.jpg"));
  EXPECT_FALSE(IsValidExportFileName("a.png"));
  EXPECT_FALSE(IsValidExportFileName(std::string(126, 'a') + ".jpg"));
  ExportCapture c;
  c.key = "m/x";
  c.stem = "capture 01/ü";
  const std::string n = ExportFileName(c);
  EXPECT_TRUE(IsValidExportFileName(n)) << n;
  EXPECT_EQ(WildbookViewpoint(Pose::kFrontLeft), "frontleft");
  EXPECT_EQ(WildbookViewpoint(Pose::kBackRight), "backright");
}

TEST(Export, RecordOnlyCapturesAreLeftOut) {
  const std::string d = Scratch();
  Shot no_image{2, Pose::kLeft, 0.5};
  no_image.with_image = false;
  WriteRun(d + "/run", "m", {{1, Pose::kLeft, 0.5}, no_image});
  const ExportSummary s = Export({d + "/run"}, ExportFormat::kLca, Cfg(), d + "/out");
  EXPECT_EQ(s.captures_read, 2);
  EXPECT_EQ(s.skipped_without_image, 1);
  EXPECT_EQ(s.captures_exported, 1);
}

TEST(Export, BadInputIsOneClearErrorAndNoOutput) {
  const std::string d = Scratch();
  WriteRun(d + "/run", "m", {{1, Pose::kLeft, 0.5}});
  auto message = [&](const std::vector<std::string>& runs, const ExportConfig& cfg,
                     const std::string& out) {
    try {
      Export(runs, ExportFormat::kWildbook, cfg, out);
    } catch (const Error& e) {
      EXPECT_FALSE(fs::exists(out)) << out;
      return std::string(e.what());
    }
    ADD_FAILURE() << "no error";
    return std::string();
  };
  // Corrupt record.
  WriteFileAtomic(d + "/bad/captures/capture_000001.json", "{\"frame\": ");
  EXPECT_NE(message({d + "/bad"}, Cfg(), d + "/o1").find("capture_000001.json: not valid JSON"),
            std::string::npos);
  // A record missing its box.
  WriteFileAtomic(d + "/nobox/captures/capture_000001.json", "{\"frame\": 1}");
  EXPECT_NE(message({d + "/nobox"}, Cfg(), d + "/o2").find("missing \"box\""), std::string::npos);
  // A detector class without a species entry.
  WriteRun(d + "/onager", "m", {{1, Pose::kLeft, 0.5}}, "kudu");
  EXPECT_NE(message({d + "/onager"}, Cfg(), d + "/o3").find("\"kudu\" has no entry"),
            std::string::npos);
  // ...which --species fixes.
  ExportConfig forced = Cfg();
  forced.species = "zebra";
  EXPECT_NO_THROW(Export({d + "/onager"}, ExportFormat::kWildbook, forced, d + "/o4"));
  // No such run; an output folder that already holds something.
  EXPECT_NE(message({d + "/nope"}, Cfg(), d + "/o5").find("no such run"), std::string::npos);
  fs::create_directories(d + "/full");
  WriteFileAtomic(d + "/full/x", "x");
  EXPECT_THROW(Export({d + "/run"}, ExportFormat::kWildbook, Cfg(), d + "/full"), Error);
  EXPECT_EQ(ReadFile(d + "/full/x"), "x");
  // Config keys.
  EXPECT_THROW(ExportConfigFromConfig(ParseConfigText("export: {frames_per_flank: 0}", "t")),
               Error);
  EXPECT_THROW(
      ExportConfigFromConfig(ParseConfigText("export: {species: {kudu: {genus: X}}}", "t")), Error);
  EXPECT_THROW(ParseExportFormat("csv"), Error);
  const ExportConfig k = ExportConfigFromConfig(ParseConfigText(
      "export: {species: {kudu: {genus: Tragelaphus, specific_epithet: strepsiceros,"
      " animal_type: kudu}}}",
      "t"));
  EXPECT_EQ(k.species_table.at("kudu").genus, "Tragelaphus");
}

TEST(Export, DefaultYamlMatchesBuiltInDefaults) {
  const Json y = LoadConfigFile(std::string(DOAC_SOURCE_DIR) + "/config/default.yaml");
  const ExportConfig a = ExportConfigFromConfig(y), b = Cfg();
  EXPECT_EQ(a.location_id, b.location_id);
  EXPECT_EQ(a.frames_per_flank, b.frames_per_flank);
  EXPECT_EQ(a.bbox_source, b.bbox_source);
  EXPECT_EQ(a.species, b.species);
  ASSERT_EQ(a.species_table.size(), b.species_table.size());
  for (const auto& [k, v] : b.species_table) {
    EXPECT_EQ(a.species_table.at(k).genus, v.genus) << k;
    EXPECT_EQ(a.species_table.at(k).specific_epithet, v.specific_epithet) << k;
    EXPECT_EQ(a.species_table.at(k).animal_type, v.animal_type) << k;
  }
  const QualityConfig q = QualityConfigFromConfig(y), r = QualityConfigFromConfig(Json::object());
  EXPECT_EQ(q.full_size_px, r.full_size_px);
  EXPECT_EQ(q.sharpness_half, r.sharpness_half);
  EXPECT_EQ(q.edge_penalty, r.edge_penalty);
  EXPECT_EQ(q.edge_margin_px, r.edge_margin_px);
}

// --- The individuals `doac identify` merged (individuals.csv) --------------

// identify found tracks 1 and 2 of mission m1 to be one zebra, not in the
// gallery, and track 3 to be the gallery's Z7.
const char kIndividualsCsv[] =
    "individual,members,photos,gallery_individual,supporting_photos,score,inliers,evidence\n"
    "m1/1,m1/1 m1/2,2,,0,0.9000,80,\"merged: m1/2 matches m1/1 with 80 inliers\"\n"
    "m1/3,m1/3,1,zebra-Z7,1,0.9500,90,\"1 of 1 photos match zebra-Z7, verified\"\n";

void WriteIdentified(const std::string& run) {
  WriteRun(run, "m1", {{1, Pose::kLeft, 0.9}, {2, Pose::kLeft, 0.6}, {3, Pose::kRight, 0.7}});
  fs::create_directories(run + "/identify");
  WriteFileAtomic(run + "/identify/individuals.csv", kIndividualsCsv);
}

std::map<std::string, std::set<std::string>> CocoIndividuals(const std::string& out) {
  std::map<std::string, std::set<std::string>> ids;  // tracking id -> individual ids
  const Json j = Load(out + "/annotations.json");
  for (const Json& a : j["annotations"]) {
    ids[a["tracking_id"].get<std::string>()].insert(a["individual_ids"][0].get<std::string>());
  }
  return ids;
}

TEST(Export, CarriesTheIndividualsIdentifyMergedAndTiedToTheGallery) {
  const std::string d = Scratch();
  WriteIdentified(d + "/run");
  // Found beside the captures (RUN/identify/individuals.csv).
  Export({d + "/run"}, ExportFormat::kCoco, Cfg(), d + "/coco");
  const auto ids = CocoIndividuals(d + "/coco");
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(ids.at("m1/1"), std::set<std::string>{DoacUuid("individual/m1/1")});
  EXPECT_EQ(ids.at("zebra-Z7"), std::set<std::string>{DoacUuid("individual/zebra-Z7")});
  // Wildbook: one encounter per merged individual, the gallery's name on it.
  Export({d + "/run"}, ExportFormat::kWildbook, Cfg(), d + "/wb");
  const Json rows = Load(d + "/wb/wildbook-rows-0001.json")["rows"];
  ASSERT_EQ(rows.size(), 2u);
  std::set<std::string> named;
  for (const Json& r : rows) {
    named.insert(r["fields"]["MarkedIndividual.individualID"].get<std::string>());
  }
  EXPECT_EQ(named, (std::set<std::string>{"m1/1", "zebra-Z7"}));
  // LCA's tracking ids are the merged ones.
  Export({d + "/run"}, ExportFormat::kLca, Cfg(), d + "/lca");
  const std::string lca = ReadFile(d + "/lca/annotations.csv");
  EXPECT_EQ(lca.find(",m1/2,"), std::string::npos);
  EXPECT_NE(lca.find(",zebra-Z7,"), std::string::npos);
  // The best K are picked per merged individual and flank: one left frame.
  ExportConfig one = Cfg();
  one.frames_per_flank = 1;
  EXPECT_EQ(Export({d + "/run"}, ExportFormat::kLca, one, d + "/best").captures_exported, 2);
  // Without identify's table every track is its own individual.
  fs::remove_all(d + "/run/identify");
  Export({d + "/run"}, ExportFormat::kCoco, Cfg(), d + "/plain");
  EXPECT_EQ(CocoIndividuals(d + "/plain").size(), 3u);
}

TEST(Export, IndividualsFlagNamesTheTableAndBadTablesAreRefused) {
  const std::string d = Scratch();
  WriteRun(d + "/run", "m1", {{1, Pose::kLeft, 0.9}, {2, Pose::kLeft, 0.6}});
  WriteFileAtomic(d + "/ind.csv", kIndividualsCsv);
  ExportConfig c = Cfg();
  c.individuals_csv = d + "/ind.csv";
  Export({d + "/run"}, ExportFormat::kCoco, c, d + "/out");
  EXPECT_EQ(CocoIndividuals(d + "/out").size(), 1u);
  // Bad tables: one line naming the file, nothing written.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"individual,photos\nm1/1,2\n", "no column \"members\""},
      {"individual,members,gallery_individual\nm1/1,m1/1 m1/2,\nm1/3,m1/2,\n", ":3: member m1/2"},
      {"individual,members,gallery_individual\nm1/1,,\n", "has no members"},
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    const std::string f = d + "/bad" + std::to_string(i) + ".csv";
    WriteFileAtomic(f, bad[i].first);
    c.individuals_csv = f;
    const std::string out = d + "/bad-out" + std::to_string(i);
    try {
      Export({d + "/run"}, ExportFormat::kCoco, c, out);
      ADD_FAILURE() << bad[i].first;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(f, 0), 0u) << m;
      EXPECT_NE(m.find(bad[i].second), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    EXPECT_FALSE(fs::exists(out));
  }
  c.individuals_csv = d + "/missing.csv";
  EXPECT_THROW(Export({d + "/run"}, ExportFormat::kCoco, c, d + "/missing-out"), Error);
  EXPECT_FALSE(fs::exists(d + "/missing-out"));
}

}  // namespace
}  // namespace doac
