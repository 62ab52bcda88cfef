#include "ibr/checksum.h"

#include <gtest/gtest.h>

namespace ibr {
namespace {

TEST(Checksum, KnownCrc32) {
  const char* s = "123456789";
  EXPECT_EQ(Crc32(s, 9), 0xCBF43926u);  // the CRC-32 check value
}

TEST(Checksum, FrameChecksumSeesEveryChannelButAlpha) {
  CameraPose pose;
  pose.eye = {0, -10, 0};
  pose.width = 4;
  pose.height = 3;
  Frame f(Camera::FromPose(pose).value());
  uint32_t base = FrameChecksum(f);
  f.color[5].a = 200;
  EXPECT_EQ(FrameChecksum(f), base);  // alpha is not part of the final image
  f.color[5].g = 1;
  EXPECT_NE(FrameChecksum(f), base);
}

}  // namespace
}  // namespace ibr
