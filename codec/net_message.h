// Network message framing of the remote protocol (docs/protocol.md): length-prefixed, CRC-
// checked messages with bounded sizes, and a stream parser that never buffers more than a
// message's declared size and refuses an oversized length before reading its body.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "codec/archive.h"
#include "ibr/camera.h"
#include "ibr/status.h"

namespace codec {

// Version 2 adds the video coding: the WLCM says which coding the session streams, and video
// frames travel as VFRM. Version 3 adds the study list (STDY) and a session opened by a DICOM
// series' identifier. Version 4 adds the error-bounded video coding (VCOR). A server still
// serves paper-coded sessions to version-1 clients.
inline constexpr uint32_t kProtocolVersion = 4;

enum class MessageType : uint32_t {
  kHello = 0x4f4c4548,       // "HELO" client -> server: version, token
  kWelcome = 0x4d434c57,     // "WLCM" server -> client: version, session, the scene header
  kPose = 0x45534f50,        // "POSE" client -> server: a camera pose
  kIRequest = 0x51455249,    // "IREQ" client -> server: send a new I-frame
  kBye = 0x20455942,         // "BYE " either way: closing
  kIFrame = 0x4d524649,      // "IFRM" server -> client: an I-frame (frame payload)
  kPredicted = 0x4d524650,   // "PFRM" server -> client: a predicted frame (frame payload)
  kVideoFrame = 0x4d524656,  // "VFRM" server -> client: a frame of the video coding (protocol 2)
  // "VCOR" server -> client: a video frame with its error-bounded layer (protocol 4): LEB128
  // length, the VFRM payload, the CORR payload (docs/format.md)
  kBoundedVideoFrame = 0x524f4356,
  kError = 0x52525245,    // "ERRR" server -> client: code and one line
  kStudies = 0x59445453,  // "STDY" server -> client: the study list (protocol 3), then BYE
};

// What either side accepts at most, per direction (a client's messages are tiny).
inline constexpr uint32_t kMaxClientPayload = 4096;
inline constexpr uint32_t kMaxServerPayload = 64u << 20;
inline constexpr uint32_t kMaxTokenBytes = 256;

struct Message {
  MessageType type;
  std::vector<uint8_t> payload;
};

// type, length, payload, CRC-32 of the three.
std::vector<uint8_t> FrameMessage(MessageType type, std::span<const uint8_t> payload);

// Feed bytes as they arrive; Next() returns a whole message, kNeedMoreBytes while one is
// incomplete, kTooLarge for a length above `maxPayload` (as soon as the length is read),
// kCorrupt for a bad CRC or an unknown type. After an error the stream is unusable.
class MessageParser {
 public:
  explicit MessageParser(uint32_t maxPayload) : max_(maxPayload) {}
  void Feed(std::span<const uint8_t> bytes);
  ibr::StatusOr<Message> Next();
  size_t buffered() const { return buffer_.size() - start_; }

 private:
  uint32_t max_;
  std::vector<uint8_t> buffer_;
  size_t start_ = 0;
  bool failed_ = false;
};

// Payloads of the client's messages.
// The HELO: the token, and which of the server's volumes (0: the first) the session is for, or
// (protocol 3) a DICOM series by its Series Instance UID, or kListStudies: send the study list.
inline constexpr uint32_t kListStudies = 0xffffffffu;
inline constexpr uint32_t kMaxSeriesUidBytes = 64;  // DICOM's limit for a UID
struct Hello {
  std::string token;
  uint32_t volume = 0;
  uint32_t version = kProtocolVersion;  // 1 to 3
  std::string series;                   // protocol 3: not empty opens this series
};
std::vector<uint8_t> EncodeHello(const std::string& token, uint32_t volume = 0,
                                 const std::string& series = "");
// Fails kUnsupported for a version other than 1 to 3, kCorrupt otherwise; the token is returned
// for a constant-time comparison by the server.
ibr::StatusOr<Hello> DecodeHello(std::span<const uint8_t> payload);
std::vector<uint8_t> EncodePose(const ibr::CameraPose& pose);
// Validated as a camera (ibr::Camera::FromPose).
ibr::StatusOr<ibr::CameraPose> DecodePose(std::span<const uint8_t> payload);

// The WLCM: the session's protocol version (the client's), its id and the scene header. Version
// 1: the HEAD payload to the end (the paper's coding only). Version 2: the HEAD payload's
// length and the payload, then the VIDC payload's length and the payload (0: the paper's coding).
struct Welcome {
  uint32_t version = kProtocolVersion;
  uint32_t session = 0;
  ArchiveHeader header;
};
std::vector<uint8_t> EncodeWelcome(const Welcome& welcome);
ibr::StatusOr<Welcome> ParseWelcome(std::span<const uint8_t> payload);

// The ERRR message: a code and one line (docs/protocol.md lists the codes).
enum class ErrorCode : uint32_t {
  kExpectedHello = 1,
  kMalformedHello = 2,  // or a version the server does not speak
  kAuthenticationFailed = 3,
  kUnexpectedMessage = 4,
  kBadPose = 5,
  kServerFull = 6,
  kNoSuchVolume = 7,
  kVideoNeedsProtocol2 = 8,
  kVideoEncoderFailed = 9,
  kSeriesUnavailable = 10,  // not in the PACS, retrieval failed, or the loader refused it
  kStudiesNeedProtocol3 = 11,
  kPacsSearchFailed = 12,
  kBoundNeedsProtocol4 = 13,  // an error-bounded video session for an older client
};
inline constexpr uint32_t kMaxErrorTextBytes = 1024;
struct ErrorMessage {
  uint32_t code = 0;  // a number: a newer server's code is still reported
  std::string text;   // one line: control characters are replaced by '?' on both sides
};
// The text is cut to kMaxErrorTextBytes.
std::vector<uint8_t> EncodeError(ErrorCode code, std::string_view text);
// Fails kCorrupt without a whole code.
ibr::StatusOr<ErrorMessage> ParseError(std::span<const uint8_t> payload);

// Compares two tokens in time that depends only on their lengths.
bool ConstantTimeEquals(const std::string& a, const std::string& b);

}  // namespace codec
