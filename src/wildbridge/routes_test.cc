#include "wildbridge/routes.h"

#include <gtest/gtest.h>

namespace doac::wildbridge {
namespace {

TEST(ClassifyReply, TheAppsTexts) {
  EXPECT_EQ(ClassifyReply(text::kTakeoff), ReplyKind::kDispatched);
  EXPECT_EQ(ClassifyReply("Received: leftX: 0.0, leftY: 0.0, rightX: 0.0, rightY: 0.0"),
            ReplyKind::kDispatched);
  EXPECT_EQ(ClassifyReply(text::kManualOverrideRejected), ReplyKind::kRejected);
  EXPECT_EQ(ClassifyReply(text::kSafetyRejected), ReplyKind::kRejected);
  EXPECT_EQ(ClassifyReply("Not Found: /send/gotoWP"), ReplyKind::kNotFound);
  EXPECT_EQ(ClassifyReply("Error processing request: For input string: \"a\""), ReplyKind::kError);
  EXPECT_EQ(ClassifyReply("Invalid input. Expected format: lat,lon,alt"), ReplyKind::kInvalid);
}

TEST(RoutesFor, BuildsDiffer) {
  EXPECT_TRUE(RoutesFor(AppBuild::kJan2026).manual_override.empty());
  EXPECT_EQ(RoutesFor(AppBuild::kMay2026).goto_waypoint, "/send/gotoWPwithPID");
  EXPECT_EQ(RoutesFor(AppBuild::kSafety).goto_waypoint, "/send/gotoWaypointHoldHeading");
  EXPECT_TRUE(RoutesFor(AppBuild::kSafety).safety_token);
  EXPECT_FALSE(RoutesFor(AppBuild::kMay2026).safety_token);
  for (AppBuild b : {AppBuild::kJan2026, AppBuild::kMay2026, AppBuild::kSafety}) {
    EXPECT_EQ(RoutesFor(b).stick, "/send/stick");
    AppBuild back;
    ASSERT_TRUE(ParseAppBuild(AppBuildName(b), &back));
    EXPECT_EQ(back, b);
  }
  AppBuild x;
  EXPECT_FALSE(ParseAppBuild("2025", &x));
}

}  // namespace
}  // namespace doac::wildbridge
