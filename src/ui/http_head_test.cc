#include "ui/http_head.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace doac::ui {
namespace {

TEST(HttpHead, ParsesTheRequestLineFieldsAndQuery) {
  const std::string bytes =
      "POST /api/hold?x=1&token=ab%2Fc HTTP/1.1\r\nHost: a\r\nX-Doac-Token:  t1 \r\n\r\nBODY";
  HttpHead h;
  size_t n = 0;
  ASSERT_EQ(ParseHttpHead(bytes, 1024, &h, &n), HeadStatus::kComplete);
  EXPECT_EQ(n, bytes.size() - 4);
  EXPECT_EQ(h.method, "POST");
  EXPECT_EQ(h.path, "/api/hold");
  EXPECT_EQ(h.QueryParam("token"), "ab/c");
  EXPECT_EQ(h.QueryParam("x"), "1");
  EXPECT_EQ(h.QueryParam("missing"), "");
  EXPECT_EQ(h.Field("x-doac-token"), "t1");
  EXPECT_FALSE(h.WantsClose());
}

TEST(HttpHead, WaitsForTheBlankLineAndLimitsTheSize) {
  HttpHead h;
  size_t n = 0;
  EXPECT_EQ(ParseHttpHead("GET / HTTP/1.1\r\nHost: a\r\n", 1024, &h, &n), HeadStatus::kIncomplete);
  EXPECT_EQ(ParseHttpHead("", 1024, &h, &n), HeadStatus::kIncomplete);
  EXPECT_EQ(ParseHttpHead("GET / HTTP/1.1\r\nX: " + std::string(2000, 'a'), 1024, &h, &n),
            HeadStatus::kTooLarge);
  EXPECT_EQ(ParseHttpHead("GET / HTTP/1.0\n\n", 1024, &h, &n), HeadStatus::kComplete);
  EXPECT_TRUE(h.WantsClose());  // HTTP/1.0 without keep-alive
  EXPECT_EQ(n, 16u);
}

TEST(HttpHead, RefusesWhatIsNotAnHttpHead) {
  HttpHead h;
  size_t n = 0;
  for (const std::string& bad : std::vector<std::string>{
           "\r\n\r\n", "GET\r\n\r\n", "GET / HTTP/2\r\n\r\n", "GET noslash HTTP/1.1\r\n\r\n",
           "GET / HTTP/1.1\r\nno colon\r\n\r\n", "GET / HTTP/1.1\r\n folded: x\r\n\r\n",
           "G(T / HTTP/1.1\r\n\r\n", std::string("GET / HTTP/1.1\r\nA: \0\r\n\r\n", 24),
           "GET / HTTP/1.1 extra\r\n\r\n"}) {
    EXPECT_EQ(ParseHttpHead(bad, 1024, &h, &n), HeadStatus::kBad) << bad;
  }
}

}  // namespace
}  // namespace doac::ui
