// The remote protocol's message framing (docs/protocol.md).
#include "codec/net_message.h"

#include <gtest/gtest.h>

#include "codec/study_list.h"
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

// Protocol 3: a session opened by a series UID, and the study list.
TEST(NetMessage, AHelloNamesASeriesByItsUidOnly) {
  auto hello = codec::DecodeHello(codec::EncodeHello("token", 0, "1.2.840.113619.2.55"));
  ASSERT_TRUE(hello.ok()) << hello.status().ToString();
  EXPECT_EQ(hello->series, "1.2.840.113619.2.55");
  EXPECT_EQ(hello->version, codec::kProtocolVersion);  // 3 or later names series
  EXPECT_GE(codec::kProtocolVersion, 3u);
  EXPECT_EQ(codec::DecodeHello(codec::EncodeHello("token", codec::kListStudies))->volume,
            codec::kListStudies);
  // Not a UID (a path, a query), or longer than DICOM allows: refused.
  for (const std::string& bad :
       std::vector<std::string>{"../../etc", "1.2&x=3", std::string(65, '1')})
    EXPECT_EQ(codec::DecodeHello(codec::EncodeHello("token", 0, bad)).status().code(),
              ibr::StatusCode::kCorrupt)
        << bad;
  // A version-2 HELO has no series field and still decodes.
  auto v2 = codec::EncodeHello("token", 1);
  v2.resize(v2.size() - 4);  // drop the empty series
  v2[8] = 2;
  auto old = codec::DecodeHello(v2);
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->volume, 1u);
  EXPECT_TRUE(old->series.empty());
}

TEST(StudyList, RoundTripsAndRefusesWhatIsNotAList) {
  codec::StudyEntry study{"1.2.3", "Doe^Jane", "ID7", "20261216", "CT head", "CT\\SR", {}};
  study.series.push_back({"1.2.3.4", -1, "CT", "axial 1 mm", 312});
  study.series.push_back({"", 2, "", "head.nrrd", 0});
  auto back = codec::ParseStudyList(codec::EncodeStudyList({study}));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), 1u);
  EXPECT_EQ((*back)[0].patientName, "Doe^Jane");
  EXPECT_EQ((*back)[0].modalities, "CT\\SR");
  ASSERT_EQ((*back)[0].series.size(), 2u);
  EXPECT_EQ((*back)[0].series[0].instances, 312u);
  EXPECT_EQ((*back)[0].series[1].index, 2);
  for (const std::string bad : {"", "[]", "{\"studies\": 3}", "{\"studies\": [{\"uid\": 1}]}",
                                "{\"studies\": [", "\xff\xfe",
                                "{\"studies\": [[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]}"}) {
    std::vector<uint8_t> bytes(bad.begin(), bad.end());
    EXPECT_EQ(codec::ParseStudyList(bytes).status().code(), ibr::StatusCode::kCorrupt) << bad;
  }
  // A valid list with a deeply nested extra field: refused before the parser builds it.
  const std::string deep = "{\"studies\": [], \"x\": " + std::string(20, '[') + std::string(20, ']') + "}";
  auto nested = codec::ParseStudyList(std::vector<uint8_t>(deep.begin(), deep.end()));
  EXPECT_NE(nested.status().message().find("nested too deep"), std::string::npos);
  const std::string shallow = "{\"studies\": [], \"x\": [[1]]}";
  EXPECT_TRUE(codec::ParseStudyList(std::vector<uint8_t>(shallow.begin(), shallow.end())).ok());
  // Invalid UTF-8 from a PACS is replaced, never a throw.
  study.patientName = "M\xfcller";
  EXPECT_TRUE(codec::ParseStudyList(codec::EncodeStudyList({study})).ok());
}

TEST(ErrorMessage, RoundTripsAsOneLineAndRefusesAPayloadWithoutACode) {
  auto e = codec::ParseError(codec::EncodeError(codec::ErrorCode::kServerFull, "server full"));
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_EQ(e->code, 6u);  // the number docs/protocol.md gives
  EXPECT_EQ(e->text, "server full");
  // A hostile server's escape sequence and newline reach no terminal; the text is bounded.
  const std::vector<uint8_t> hostile = {99, 0, 0, 0, 'a', 0x1b, '[', '2', 'J', '\n', 'b'};
  auto h = codec::ParseError(hostile);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->code, 99u);  // an unknown code is still reported
  EXPECT_EQ(h->text, "a?[2J?b");
  auto longText =
      codec::ParseError(codec::EncodeError(codec::ErrorCode::kBadPose, std::string(5000, 'x')));
  EXPECT_EQ(longText->text.size(), codec::kMaxErrorTextBytes);
  for (size_t n = 0; n < 4; ++n)
    EXPECT_EQ(codec::ParseError(std::vector<uint8_t>(n, 1)).status().code(),
              ibr::StatusCode::kCorrupt);
}

}  // namespace
