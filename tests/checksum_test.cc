#include "ibr/checksum.h"

#include <gtest/gtest.h>

namespace ibr {
namespace {

TEST(Checksum, KnownCrc32) {
  const char* s = "123456789";
  EXPECT_EQ(Crc32(s, 9), 0xCBF43926u);  // the CRC-32 check value
}

// A blank frame of w x h pixels.
Frame BlankFrame(int w, int h) {
  CameraPose pose;
  pose.eye = {0, -10, 0};
  pose.width = w;
  pose.height = h;
  return Frame(Camera::FromPose(pose).value());
}

TEST(Checksum, FrameChecksumSeesEveryChannelButAlpha) {
  Frame f = BlankFrame(4, 3);
  uint32_t base = FrameChecksum(f);
  f.color[5].a = 200;
  EXPECT_EQ(FrameChecksum(f), base);  // alpha is not part of the final image
  f.color[5].g = 1;
  EXPECT_NE(FrameChecksum(f), base);
}

// The checksum is the CRC of the final image's RGB bytes in scanline order (the archives' frame
// checksums), on an odd-sized frame with distinct bytes everywhere.
TEST(Checksum, FrameChecksumIsTheCrcOfTheRgbBytes) {
  Frame f = BlankFrame(7, 5);
  for (size_t i = 0; i < f.PixelCount(); ++i)
    f.color[i] = {static_cast<uint8_t>(3 * i), static_cast<uint8_t>(3 * i + 1),
                  static_cast<uint8_t>(3 * i + 2), static_cast<uint8_t>(i)};
  const std::vector<uint8_t> rgb = RgbBytes(f);
  EXPECT_EQ(FrameChecksum(f), Crc32(rgb.data(), rgb.size()));
  std::vector<uint8_t> counted(rgb.size());
  for (size_t k = 0; k < counted.size(); ++k) counted[k] = static_cast<uint8_t>(k);
  EXPECT_EQ(rgb, counted);  // the bytes in scanline order, R, G, B
}

}  // namespace
}  // namespace ibr
