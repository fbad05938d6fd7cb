#include "run/events_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/csv.h"

namespace doac {
namespace {

std::vector<std::string> Fields(const std::string& row) {
  std::vector<std::string> f;
  size_t pos = 0;
  int line = 1;
  EXPECT_TRUE(NextCsvRecord(row + "\n", &pos, &line, &f));
  return f;
}

std::string Field(const std::vector<std::string>& f, const std::string& name) {
  const std::vector<std::string> h = Fields(EventsCsvHeader());
  for (size_t i = 0; i < h.size(); ++i) {
    if (h[i] == name) return i < f.size() ? f[i] : "<missing>";
  }
  return "<no such column>";
}

// Abuse (issue 26): after a non-finite telemetry fault events.csv kept rows
// with "nan" in the box and the yaw.
TEST(EventsLog, NonFiniteValuesAreEmptyFieldsNeverNan) {
  FrameInput f;
  f.frame_idx = 7;
  f.width = 1920;
  f.height = 1080;
  ControlOutput o;
  o.has_target = true;
  const float nan = std::nanf("");
  o.target_box = {nan, 10, 200, nan};
  o.target_conf = nan;
  o.target_cls = 0;
  o.cmd.forward = 0.5f;
  o.cmd.yaw_rate = nan;
  o.cmd.lateral = INFINITY;
  o.cmd.vertical = -INFINITY;
  const std::string row = EventsCsvRow(f, o, std::nan(""));
  EXPECT_EQ(row.find("nan"), std::string::npos) << row;
  EXPECT_EQ(row.find("inf"), std::string::npos) << row;
  const std::vector<std::string> fields = Fields(row);
  ASSERT_EQ(fields.size(), Fields(EventsCsvHeader()).size()) << row;
  for (const char* empty :
       {"bbox_w", "bbox_h", "min_side", "x1", "y2", "det_conf", "yaw", "lateral", "vertical"}) {
    EXPECT_EQ(Field(fields, empty), "") << empty << " in " << row;
  }
  EXPECT_EQ(Field(fields, "y1"), "10");
  EXPECT_EQ(Field(fields, "x2"), "200");
  EXPECT_EQ(Field(fields, "forward"), "0.5");
  EXPECT_EQ(Field(fields, "frame_min"), "1080");
  EXPECT_EQ(Field(fields, "latency_ms"), "");
}

}  // namespace
}  // namespace doac
