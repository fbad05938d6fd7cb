#include "arsdk/wire.h"

#include <gtest/gtest.h>

namespace doac::arsdk {
namespace {

TEST(ArsdkWire, HeaderIsTypeBufferSeqAndLittleEndianTotalSize) {
  Frame f;
  f.type = kFrameDataWithAck;
  f.buffer = kBufferC2dAck;
  f.seq = 200;
  f.payload = {1, 0, 1, 0};
  const std::vector<uint8_t> b = EncodeFrame(f);
  const std::vector<uint8_t> want = {4, 11, 200, 11, 0, 0, 0, 1, 0, 1, 0};
  EXPECT_EQ(b, want);
}

TEST(ArsdkWire, SplitsFramesPackedInOneDatagram) {
  std::vector<uint8_t> d;
  for (uint8_t i = 0; i < 3; ++i) {
    Frame f;
    f.buffer = 127;
    f.seq = i;
    f.payload.assign(i + 4, i);
    AppendFrame(f, &d);
  }
  SplitStats st;
  const auto frames = SplitDatagram(d.data(), d.size(), &st);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[2].seq, 2);
  EXPECT_EQ(frames[2].payload.size(), 6u);
  EXPECT_EQ(st.frames, 3u);
  EXPECT_EQ(st.bad_frames, 0u);
}

TEST(ArsdkWire, CorruptHeadersEndTheDatagramWithoutCrashing) {
  Frame good;
  good.payload = {1, 4, 6, 0};
  std::vector<uint8_t> d = EncodeFrame(good);
  // Type 9, a size past the end, a size below the header, a short tail.
  const std::vector<std::vector<uint8_t>> bad = {
      {9, 10, 0, 7, 0, 0, 0}, {2, 10, 0, 200, 0, 0, 0}, {2, 10, 0, 3, 0, 0, 0}, {2, 10}};
  for (const auto& b : bad) {
    std::vector<uint8_t> x = d;
    x.insert(x.end(), b.begin(), b.end());
    x.insert(x.end(), d.begin(), d.end());  // a good frame after the bad one is lost too
    SplitStats st;
    const auto frames = SplitDatagram(x.data(), x.size(), &st);
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0].payload, good.payload);
    EXPECT_EQ(st.bad_frames, 1u);
    EXPECT_EQ(st.dropped_bytes, b.size() + d.size());
  }
  SplitStats st;
  EXPECT_TRUE(SplitDatagram(nullptr, 0, &st).empty());
}

TEST(ArsdkWire, ArgumentsRoundTripLittleEndian) {
  ArgWriter w(CommandKey{143, 0, 40});
  w.Put(uint8_t{7});
  w.Put(int8_t{-3});
  w.Put(uint16_t{0x1234});
  w.Put(int16_t{-2});
  w.Put(uint32_t{0xdeadbeef});
  w.Put(int32_t{-5});
  w.Put(uint64_t{0x0102030405060708ull});
  w.Put(int64_t{-9});
  w.Put(1.5f);
  w.Put(-2.25);
  w.Put(std::string("img_0007.jpg"));
  const auto& b = w.bytes();
  EXPECT_EQ(b[0], 143);
  EXPECT_EQ(b[2], 40);
  EXPECT_EQ(b[3], 0);
  EXPECT_EQ(b[6], 0x34);   // u16 low byte first
  EXPECT_EQ(b.back(), 0);  // string NUL
  CommandKey key;
  ASSERT_TRUE(ReadCommandKey(b, &key));
  EXPECT_EQ(key, (CommandKey{143, 0, 40}));
  ArgReader r(b.data() + 4, b.size() - 4);
  uint8_t u8;
  int8_t i8;
  uint16_t u16;
  int16_t i16;
  uint32_t u32;
  int32_t i32;
  uint64_t u64;
  int64_t i64;
  float f;
  double d;
  std::string s;
  ASSERT_TRUE(r.Get(&u8) && r.Get(&i8) && r.Get(&u16) && r.Get(&i16) && r.Get(&u32) &&
              r.Get(&i32) && r.Get(&u64) && r.Get(&i64) && r.Get(&f) && r.Get(&d) && r.Get(&s));
  EXPECT_EQ(u8, 7);
  EXPECT_EQ(i8, -3);
  EXPECT_EQ(u16, 0x1234);
  EXPECT_EQ(i16, -2);
  EXPECT_EQ(u32, 0xdeadbeefu);
  EXPECT_EQ(i32, -5);
  EXPECT_EQ(u64, 0x0102030405060708ull);
  EXPECT_EQ(i64, -9);
  EXPECT_EQ(f, 1.5f);
  EXPECT_EQ(d, -2.25);
  EXPECT_EQ(s, "img_0007.jpg");
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_FALSE(r.Get(&u8));
}

TEST(ArsdkWire, ReaderRefusesShortValuesAndUnterminatedStrings) {
  const uint8_t three[] = {1, 2, 3};
  ArgReader r(three, 3);
  uint32_t u;
  EXPECT_FALSE(r.Get(&u));
  std::string s;
  EXPECT_FALSE(r.Get(&s));
  EXPECT_EQ(r.remaining(), 3u);  // nothing consumed by failed reads
}

}  // namespace
}  // namespace doac::arsdk
