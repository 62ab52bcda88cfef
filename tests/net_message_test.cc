// The remote protocol's message framing (docs/protocol.md).
#include "codec/net_message.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace {

using codec::MessageParser;
using codec::MessageType;

TEST(NetMessage, MessagesSurviveAnySplitOfTheStream) {
  std::vector<uint8_t> stream;
  auto pose = LookAt({1, -300, 2}, {0, 0, 0}, 320, 240).pose();
  for (int i = 0; i < 3; ++i) {
    auto m = codec::FrameMessage(MessageType::kPose, codec::EncodePose(pose));
    stream.insert(stream.end(), m.begin(), m.end());
  }
  auto hello = codec::FrameMessage(MessageType::kHello, codec::EncodeHello("s3cret"));
  stream.insert(stream.end(), hello.begin(), hello.end());
  for (size_t chunk : {1u, 3u, 7u, 1000u}) {
    MessageParser parser(codec::kMaxClientPayload);
    std::vector<codec::Message> got;
    for (size_t at = 0; at < stream.size(); at += chunk) {
      parser.Feed(std::span(stream).subspan(at, std::min(chunk, stream.size() - at)));
      while (true) {
        auto m = parser.Next();
        if (!m.ok()) {
          ASSERT_EQ(m.status().code(), ibr::StatusCode::kNeedMoreBytes) << m.status().message();
          break;
        }
        got.push_back(std::move(m).value());
      }
    }
    ASSERT_EQ(got.size(), 4u) << chunk;
    EXPECT_EQ(codec::DecodePose(got[1].payload).value(), pose);
    EXPECT_EQ(got[3].type, MessageType::kHello);
    EXPECT_EQ(codec::DecodeHello(got[3].payload).value().token, "s3cret");
  EXPECT_EQ(codec::DecodeHello(codec::EncodeHello("t", 3)).value().volume, 3u);
  }
}

TEST(NetMessage, OversizedLengthIsRefusedBeforeTheBodyArrives) {
  MessageParser parser(codec::kMaxClientPayload);
  std::vector<uint8_t> header = {'P', 'O', 'S', 'E', 0, 0, 0, 0x40};  // 1 GiB
  parser.Feed(header);
  auto m = parser.Next();
  EXPECT_EQ(m.status().code(), ibr::StatusCode::kTooLarge);
  EXPECT_EQ(parser.Next().status().code(), ibr::StatusCode::kCorrupt);  // stays failed
}

TEST(NetMessage, GarbageBitFlipsAndUnknownTypesAreRefused) {
  MessageParser garbage(codec::kMaxClientPayload);
  std::vector<uint8_t> junk(64, 0x5a);
  garbage.Feed(junk);
  EXPECT_FALSE(garbage.Next().ok());
  auto m = codec::FrameMessage(MessageType::kBye, {});
  for (size_t i = 0; i < m.size(); ++i) {
    auto b = m;
    b[i] ^= 0x01;
    MessageParser p(codec::kMaxClientPayload);
    p.Feed(b);
    auto r = p.Next();
    // A flipped type, length or CRC never yields a message: an error, or waiting for bytes
    // a longer length promises.
    EXPECT_FALSE(r.ok()) << i;
  }
}

TEST(NetMessage, HelloAndPoseAreValidated) {
  EXPECT_EQ(codec::DecodeHello(codec::EncodeHello(std::string(300, 'x'))).status().code(),
            ibr::StatusCode::kCorrupt);
  auto hello = codec::EncodeHello("t");
  hello[8] = 9;  // version 9
  EXPECT_EQ(codec::DecodeHello(hello).status().code(), ibr::StatusCode::kUnsupported);
  auto pose = LookAt({0, -10, 0}, {0, 0, 0}, 16, 16).pose();
  pose.target = pose.eye;  // degenerate
  EXPECT_FALSE(codec::DecodePose(codec::EncodePose(pose)).ok());
  auto bytes = codec::EncodePose(LookAt({0, -10, 0}, {0, 0, 0}, 16, 16).pose());
  bytes.pop_back();
  EXPECT_FALSE(codec::DecodePose(bytes).ok());
  EXPECT_TRUE(codec::ConstantTimeEquals("abc", "abc"));
  EXPECT_FALSE(codec::ConstantTimeEquals("abc", "abd"));
  EXPECT_FALSE(codec::ConstantTimeEquals("abc", "abcd"));
  EXPECT_FALSE(codec::ConstantTimeEquals("", "a"));
}

}  // namespace
