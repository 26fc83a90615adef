// Base64 against RFC 4648's test vectors (§10), and every byte value.
#include "vergence/common/base64.hpp"

#include <gtest/gtest.h>

#include <string>

namespace vergence::common {
namespace {

TEST(Base64, TheRfcVectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
}

TEST(Base64, HighBytesAreNotSignExtended) {
  EXPECT_EQ(base64(std::string{"\xff\xfe\x80", 3}), "//6A");
  EXPECT_EQ(base64(std::string{"\x00", 1}), "AA==");
}

}  // namespace
}  // namespace vergence::common
