#include "codec/net_message.h"

#include <algorithm>

#include "codec/byte_io.h"
#include "ibr/checksum.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {
constexpr char kHelloMagic[8] = {'I', 'B', 'R', 'A', 'C', 'N', 'E', 'T'};
bool KnownType(uint32_t t) {
  switch (static_cast<MessageType>(t)) {
    case MessageType::kHello:
    case MessageType::kWelcome:
    case MessageType::kPose:
    case MessageType::kIRequest:
    case MessageType::kBye:
    case MessageType::kIFrame:
    case MessageType::kPredicted:
    case MessageType::kVideoFrame:
    case MessageType::kBoundedVideoFrame:
    case MessageType::kError:
    case MessageType::kStudies:
      return true;
  }
  return false;
}
}  // namespace

std::vector<uint8_t> FrameMessage(MessageType type, std::span<const uint8_t> payload) {
  ByteWriter w;
  w.U32(static_cast<uint32_t>(type));
  w.U32(static_cast<uint32_t>(payload.size()));
  w.Bytes(payload);
  w.U32(ibr::Crc32(w.bytes().data(), w.bytes().size()));
  return std::move(w.bytes());
}

void MessageParser::Feed(std::span<const uint8_t> bytes) {
  if (failed_) return;
  if (start_ > 0 && start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

ibr::StatusOr<Message> MessageParser::Next() {
  if (failed_) return Status(StatusCode::kCorrupt, "the stream failed earlier");
  const size_t have = buffer_.size() - start_;
  if (have < 8) return Status(StatusCode::kNeedMoreBytes, "message header incomplete");
  const std::span<const uint8_t> all(buffer_);
  ByteReader h(all.subspan(start_, 8));
  const uint32_t type = h.U32(), length = h.U32();
  if (length > max_) {
    failed_ = true;
    return Status(StatusCode::kTooLarge, "message of " + std::to_string(length) +
                                             " bytes, more than the " + std::to_string(max_) +
                                             " accepted");
  }
  if (!KnownType(type)) {
    failed_ = true;
    return Status(StatusCode::kCorrupt, "unknown message type");
  }
  if (have < 12 + static_cast<size_t>(length))
    return Status(StatusCode::kNeedMoreBytes, "message body incomplete");
  ByteReader c(all.subspan(start_ + 8 + length, 4));
#ifdef IBRAC_FUZZ_NO_CRC  // a fuzzing build: see codec/archive.cc
  const bool crcFails = false;
  (void)c;
#else
  const bool crcFails = ibr::Crc32(buffer_.data() + start_, 8 + length) != c.U32();
#endif
  if (crcFails) {
    failed_ = true;
    return Status(StatusCode::kCorrupt, "message fails its CRC");
  }
  Message m{
      static_cast<MessageType>(type),
      std::vector<uint8_t>(buffer_.begin() + static_cast<std::ptrdiff_t>(start_ + 8),
                           buffer_.begin() + static_cast<std::ptrdiff_t>(start_ + 8 + length))};
  start_ += 12 + length;
  if (start_ > (1u << 20) && start_ * 2 > buffer_.size()) {  // keep the buffer from growing
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  return m;
}

std::vector<uint8_t> EncodeHello(const std::string& token, uint32_t volume,
                                 const std::string& series) {
  ByteWriter w;
  for (char c : kHelloMagic) w.U8(static_cast<uint8_t>(c));
  w.U32(kProtocolVersion);
  w.U32(static_cast<uint32_t>(token.size()));
  w.Bytes(std::span(reinterpret_cast<const uint8_t*>(token.data()), token.size()));
  w.U32(volume);
  w.U32(static_cast<uint32_t>(series.size()));
  w.Bytes(std::span(reinterpret_cast<const uint8_t*>(series.data()), series.size()));
  return std::move(w.bytes());
}

namespace {
// A series UID: digits and dots only (DICOM PS3.5 9.1), at most 64.
bool ValidUid(const std::string& uid) {
  return uid.size() <= kMaxSeriesUidBytes && std::all_of(uid.begin(), uid.end(), [](char c) {
           return c == '.' || (c >= '0' && c <= '9');
         });
}
}  // namespace

ibr::StatusOr<Hello> DecodeHello(std::span<const uint8_t> payload) {
  ByteReader r(payload);
  for (char c : kHelloMagic)
    if (r.U8() != static_cast<uint8_t>(c))
      return Status(StatusCode::kCorrupt, "not an ibrac client");
  const uint32_t version = r.U32();
  if (!r.ok()) return Status(StatusCode::kCorrupt, "hello too short");
  if (version < 1 || version > kProtocolVersion)
    return Status(StatusCode::kUnsupported, "protocol version " + std::to_string(version) +
                                                ", this server speaks 1 to " +
                                                std::to_string(kProtocolVersion));
  const uint32_t n = r.U32();
  const uint8_t* data;
  if (!r.ok() || n > kMaxTokenBytes || !r.Take(n, &data))
    return Status(StatusCode::kCorrupt, "hello token malformed");
  Hello hello{std::string(reinterpret_cast<const char*>(data), n), r.U32(), version, ""};
  if (version >= 3) {
    const uint32_t m = r.U32();
    if (!r.ok() || m > kMaxSeriesUidBytes || !r.Take(m, &data))
      return Status(StatusCode::kCorrupt, "hello series malformed");
    hello.series.assign(reinterpret_cast<const char*>(data), m);
    if (!ValidUid(hello.series)) return Status(StatusCode::kCorrupt, "hello series is not a UID");
  }
  if (!r.ok() || r.remaining() != 0) return Status(StatusCode::kCorrupt, "hello malformed");
  return hello;
}

std::vector<uint8_t> EncodeWelcome(const Welcome& w) {
  ByteWriter b;
  b.U32(w.version);
  b.U32(w.session);
  const std::vector<uint8_t> head = EncodeHeaderPayload(w.header);
  if (w.version == 1) {
    b.Bytes(head);
    return std::move(b.bytes());
  }
  b.U32(static_cast<uint32_t>(head.size()));
  b.Bytes(head);
  const std::vector<uint8_t> video =
      w.header.coding == Coding::kVideo ? EncodeVideoCodingPayload(w.header) : std::vector<uint8_t>();
  b.U32(static_cast<uint32_t>(video.size()));
  b.Bytes(video);
  return std::move(b.bytes());
}

ibr::StatusOr<Welcome> ParseWelcome(std::span<const uint8_t> payload) {
  ByteReader r(payload);
  Welcome w;
  w.version = r.U32();
  w.session = r.U32();
  if (!r.ok()) return Status(StatusCode::kCorrupt, "welcome too short");
  if (w.version < 1 || w.version > kProtocolVersion)
    return Status(StatusCode::kUnsupported, "the server speaks protocol " +
                                                std::to_string(w.version) + ", we speak 1 to " +
                                                std::to_string(kProtocolVersion));
  std::span<const uint8_t> head = payload.subspan(8), video;
  if (w.version >= 2) {
    const uint8_t* data = nullptr;
    const uint32_t headBytes = r.U32();
    if (!r.ok() || !r.Take(headBytes, &data)) return Status(StatusCode::kCorrupt, "welcome malformed");
    head = std::span(data, headBytes);
    const uint32_t videoBytes = r.U32();
    if (!r.ok() || !r.Take(videoBytes, &data) || r.remaining() != 0)
      return Status(StatusCode::kCorrupt, "welcome malformed");
    video = std::span(data, videoBytes);
  }
  auto header = ParseHeaderPayload(head);
  if (!header.ok()) return header.status();
  w.header = std::move(header).value();
  if (!video.empty()) IBR_RETURN_IF_ERROR(ParseVideoCodingPayload(video, &w.header));
  return w;
}

std::vector<uint8_t> EncodePose(const ibr::CameraPose& p) {
  ByteWriter w;
  for (ibr::Vec3 v : {p.eye, p.target, p.up}) {
    w.F64(v.x);
    w.F64(v.y);
    w.F64(v.z);
  }
  w.F64(p.fovYDegrees);
  w.U32(static_cast<uint32_t>(p.width));
  w.U32(static_cast<uint32_t>(p.height));
  return std::move(w.bytes());
}

ibr::StatusOr<ibr::CameraPose> DecodePose(std::span<const uint8_t> payload) {
  ByteReader r(payload);
  ibr::CameraPose p;
  for (ibr::Vec3* v : {&p.eye, &p.target, &p.up}) {
    v->x = r.F64();
    v->y = r.F64();
    v->z = r.F64();
  }
  p.fovYDegrees = r.F64();
  const uint32_t w = r.U32(), h = r.U32();
  if (!r.ok() || r.remaining() != 0) return Status(StatusCode::kCorrupt, "pose malformed");
  if (w > static_cast<uint32_t>(ibr::kMaxImageSide) ||
      h > static_cast<uint32_t>(ibr::kMaxImageSide))
    return Status(StatusCode::kCorrupt, "pose image size out of range");
  p.width = static_cast<int>(w);
  p.height = static_cast<int>(h);
  auto cam = ibr::Camera::FromPose(p);
  if (!cam.ok()) return Status(StatusCode::kCorrupt, "pose: " + cam.status().message());
  return p;
}

namespace {
// One printable line: what a hostile peer sends never reaches a terminal as control bytes.
std::string OneLine(std::string_view text) {
  std::string line(text.substr(0, kMaxErrorTextBytes));
  for (char& c : line)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return line;
}
}  // namespace

std::vector<uint8_t> EncodeError(ErrorCode code, std::string_view text) {
  ByteWriter w;
  w.U32(static_cast<uint32_t>(code));
  const std::string line = OneLine(text);
  w.Bytes(std::span(reinterpret_cast<const uint8_t*>(line.data()), line.size()));
  return w.bytes();
}

ibr::StatusOr<ErrorMessage> ParseError(std::span<const uint8_t> payload) {
  if (payload.size() < 4) return Status(StatusCode::kCorrupt, "ERRR without a code");
  ByteReader r(payload);
  ErrorMessage e;
  e.code = r.U32();
  e.text = OneLine(
      std::string_view(reinterpret_cast<const char*>(payload.data()) + 4, payload.size() - 4));
  return e;
}

bool ConstantTimeEquals(const std::string& a, const std::string& b) {
  const size_t n = std::max(a.size(), b.size());
  unsigned diff = static_cast<unsigned>(a.size() ^ b.size());
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0;
}

}  // namespace codec
