#include "runtime/core/bytes.h"

#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

namespace firefleet::core {
namespace {

std::span<const std::uint8_t> Text(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Fnv1a64, MatchesThePublishedTestVectors) {
  EXPECT_EQ(Fnv1a64({}), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64(Text("a")), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a64(Text("foobar")), 0x85944171f73967e8ULL);
  // Continuing a hash equals hashing the concatenation.
  EXPECT_EQ(Fnv1a64(Text("bar"), Fnv1a64(Text("foo"))), Fnv1a64(Text("foobar")));
}

TEST(ByteBuffers, RoundTripAndReportWhatWasCutShort) {
  ByteWriter w;
  w.Put<std::uint32_t>(7);
  w.Put<double>(-2.5);
  const std::array<float, 3> floats = {1.0F, 2.0F, 3.5F};
  w.PutFloats(floats);
  w.PutRaw("xy", 2);
  EXPECT_EQ(w.bytes().size(), 4u + 8u + 8u + 12u + 2u);

  ByteReader r(w.bytes(), "test file");
  EXPECT_EQ(r.Get<std::uint32_t>("a count"), 7u);
  EXPECT_EQ(r.Get<double>("a value"), -2.5);
  std::array<float, 3> back{};
  r.GetFloats(back, "weights");
  EXPECT_EQ(back, floats);
  char xy[2];
  r.GetRaw(xy, 2, "the tail");
  EXPECT_EQ(std::string(xy, 2), "xy");
  EXPECT_EQ(r.pos(), w.bytes().size());
  try {
    r.Get<std::uint8_t>("one more byte");
    FAIL() << "read past the end";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "test file: truncated (34 bytes) while reading one more byte at byte 34");
  }
  ByteReader wrong(w.bytes(), "test file");
  wrong.Get<std::uint32_t>();
  wrong.Get<double>();
  std::array<float, 2> small{};
  EXPECT_THROW(wrong.GetFloats(small, "weights"), Error);
}

}  // namespace
}  // namespace firefleet::core
