#include "core/utf8.h"

#include <gtest/gtest.h>

namespace doac {
namespace {

TEST(Utf8, FindsTheFirstInvalidByte) {
  EXPECT_EQ(InvalidUtf8At("plain ascii"), std::string_view::npos);
  EXPECT_EQ(InvalidUtf8At("Grévy's zebra \xE2\x80\x94 \xF0\x9F\xA6\x93"), std::string_view::npos);
  EXPECT_EQ(InvalidUtf8At("ab\xD8"), 2u);            // cut sequence
  EXPECT_EQ(InvalidUtf8At("a\x80z"), 1u);            // lone continuation byte
  EXPECT_EQ(InvalidUtf8At("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(InvalidUtf8At("x\xED\xA0\x80"), 1u);     // surrogate
  EXPECT_EQ(InvalidUtf8At("\xF4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(LineOf("a\nb\nc\xFF", 5), "line 3");
}

}  // namespace
}  // namespace doac
