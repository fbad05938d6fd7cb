#include "core/text.h"

#include <gtest/gtest.h>

#include <string>

namespace doac {
namespace {

TEST(NotTextReason, TextPasses) {
  EXPECT_EQ(NotTextReason(""), "");
  EXPECT_EQ(NotTextReason("clips/DJI_0001.MP4"), "");
  EXPECT_EQ(NotTextReason("a\tb\r"), "");  // tab, and CR of a CRLF line
  EXPECT_EQ(NotTextReason("Gel\xc3\xa4nde/\xe6\x97\xa5.mp4 \xf0\x9f\xa6\x93"), "");
}

TEST(NotTextReason, BinaryNamesWhatAndWhere) {
  EXPECT_EQ(NotTextReason(std::string("ab\0c", 4)), "NUL byte at column 3");
  EXPECT_EQ(NotTextReason("\x7f"
                          "ELF"),
            "control character 0x7f at column 1");
  EXPECT_EQ(NotTextReason("a\x1b[0m"), "control character 0x1b at column 2");
  EXPECT_EQ(NotTextReason("a\rb"), "control character 0x0d at column 2");
  EXPECT_EQ(NotTextReason("x\xff"), "invalid UTF-8 at column 2");
  EXPECT_EQ(NotTextReason("x\xc3"), "invalid UTF-8 at column 2");             // cut short
  EXPECT_EQ(NotTextReason("\xc0\xaf"), "invalid UTF-8 at column 1");          // overlong '/'
  EXPECT_EQ(NotTextReason("\xed\xa0\x80"), "invalid UTF-8 at column 1");      // a surrogate
  EXPECT_EQ(NotTextReason("\xf4\x90\x80\x80"), "invalid UTF-8 at column 1");  // > U+10FFFF
}

TEST(Utf8, FindsTheFirstInvalidByte) {
  EXPECT_EQ(InvalidUtf8At("plain ascii"), std::string_view::npos);
  EXPECT_EQ(InvalidUtf8At("Grévy's zebra \xE2\x80\x94 \xF0\x9F\xA6\x93"), std::string_view::npos);
  EXPECT_EQ(InvalidUtf8At("ab\xD8"), 2u);            // cut sequence
  EXPECT_EQ(InvalidUtf8At("a\x80z"), 1u);            // lone continuation byte
  EXPECT_EQ(InvalidUtf8At("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(InvalidUtf8At("x\xED\xA0\x80"), 1u);     // surrogate
  EXPECT_EQ(InvalidUtf8At("\xF4\x90\x80\x80"), 0u);  // above U+10FFFF
}

}  // namespace
}  // namespace doac

namespace doac {
namespace {

TEST(Fixed, FormatsWithTheDigitsAskedWhateverTheSize) {
  EXPECT_EQ(Fixed(2.5, 2), "2.50");
  EXPECT_EQ(Fixed(-0.125, 1), "-0.1");
  EXPECT_EQ(Fixed(3.0, 0), "3");
  EXPECT_EQ(Fixed(1e300, 1).size(), 303u);  // 301 digits, the point and one more
  EXPECT_EQ(Fixed(1e300, 1).substr(0, 2), "10");
}

}  // namespace
}  // namespace doac
