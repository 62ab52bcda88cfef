// A frame's colour coded by libaom AV1, with R_I's warp offered as one reference beside the
// codec's own (DESIGN.md: replacing the codec's references was measured worse). The encoder
// returns what the decoder will reconstruct, so a closed loop can predict from it.
//
// Reference slots (AV1 keeps 8): frame t after a key frame predicts from LAST (frame t - 1),
// LAST2 (frame t - 2) and GOLDEN, whose slot holds frame t - 3: either that frame (the codec's
// own third reference) or, overwritten by both sides before the frame is coded
// (AV1_SET_REFERENCE), the warp. The frame then refreshes that slot, so the three rotate and the
// warp's display order is recent. After a key frame every slot shares the key frame's buffer,
// so the first frame after it takes no warp (WarpAllowed).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ibr/status.h"

namespace codec {

// How RGB enters the codec's three planes. GBR: G as luma, B and R as chroma, 4:4:4 (no
// conversion); YCoCg: an integer lossy transform (Y = (R + 2G + B) / 4 ...), 4:4:4 or with
// chroma subsampled 4:2:0; YCoCg-R 10-bit: the reversible YCoCg-R in a 10-bit 4:4:4 stream
// (Y x 4, Co x 2 + 512, Cg x 2 + 512: every plane on the scale of YCoCg x 4), so the transform
// loses nothing and the codec works at 10 bits. Both sides convert with the same integer code.
enum class Av1Layout : uint8_t { kGbr444 = 0, kYcocg444 = 1, kYcocg420 = 2, kYcocgR444x10 = 3 };
inline constexpr uint8_t kAv1LayoutCount = 4;
const char* Av1LayoutName(Av1Layout layout);
bool ParseAv1Layout(const std::string& name, Av1Layout* layout);

struct Av1Settings {
  int quantizer = 32;  // libaom's constant-quality level, 0..63 (the quality knob)
  int cpuUsed = 4;     // libaom's speed, 0..8 (good-quality mode)
  Av1Layout layout = Av1Layout::kYcocgR444x10;
};

// Whether a temporal unit starts with a key frame (false for bytes that are not a unit).
bool Av1IsKeyFrame(std::span<const uint8_t> unit);

// Whether the frame `sinceKey` frames after a key frame (1 = the next one) can take a warp.
inline bool WarpAllowed(uint32_t sinceKey) { return sinceKey >= 2; }

// Which of AV1's 8 reference slots an inter frame names, may predict from and refreshes, and
// where the warp goes (overwritten by both sides before the frame is coded). Named references:
// 0 LAST, 1 LAST2, 2 LAST3, 3 GOLDEN, 4 BWDREF, 5 ALTREF2, 6 ALTREF (aomcx.h). A slot that
// still shares a key frame's buffer with another must not take a warp.
struct Av1ReferencePlan {
  std::array<int8_t, 7> slot{};  // the slot each named reference reads
  uint8_t use = 1;               // bit r: named reference r may be predicted from
  uint8_t refresh = 0;           // bit s: the frame is stored into slot s
  int warpSlot = -1;             // the slot the warp is written into (-1: no warp)
};
// The in-order structure (the header comment): frame `sinceKey` after a key frame.
Av1ReferencePlan InOrderPlan(uint32_t sinceKey, bool warp);

class Av1Encoder {
 public:
  static ibr::StatusOr<std::unique_ptr<Av1Encoder>> Create(int width, int height,
                                                           const Av1Settings& settings);
  ~Av1Encoder();
  Av1Encoder(const Av1Encoder&) = delete;
  Av1Encoder& operator=(const Av1Encoder&) = delete;
  // Codes one frame given as RGB (3 bytes a pixel, scanline order). `warp` (same layout), when
  // not empty, is offered as a reference (WarpAllowed must hold); `key` makes an intra frame.
  // Returns the temporal unit's bytes; `recon` receives the RGB a decoder will show.
  ibr::StatusOr<std::vector<uint8_t>> Encode(std::span<const uint8_t> rgb,
                                             std::span<const uint8_t> warp, bool key,
                                             std::vector<uint8_t>* recon);
  // An inter frame by an explicit plan (`warp` empty exactly when plan.warpSlot is -1).
  ibr::StatusOr<std::vector<uint8_t>> Encode(std::span<const uint8_t> rgb,
                                             std::span<const uint8_t> warp,
                                             const Av1ReferencePlan& plan,
                                             std::vector<uint8_t>* recon);
  // The quantizer (0..63) of the frames after this call (rate control: codec/rate_control.h).
  ibr::Status SetQuantizer(int quantizer);

 private:
  struct Impl;
  explicit Av1Encoder(std::unique_ptr<Impl> impl);
  // A key frame (`plan` null) or an inter frame by `plan`.
  ibr::StatusOr<std::vector<uint8_t>> EncodeFrame(std::span<const uint8_t> rgb,
                                                  std::span<const uint8_t> warp,
                                                  const Av1ReferencePlan* plan,
                                                  std::vector<uint8_t>* recon);
  std::unique_ptr<Impl> impl_;
};

// The whole sequence known ahead (an archive of a path no frame of which takes the warp):
// libaom's own look-ahead coding, as its good-quality mode does by default: `lookahead` frames
// held back, alt-ref frames (temporally filtered, hidden), a quantizer per frame around the
// constant-quality level. No warp can be offered (frames are not coded in display order).
// Units still come out one per frame, in display order, each showing exactly one frame.
class Av1LookaheadEncoder {
 public:
  static ibr::StatusOr<std::unique_ptr<Av1LookaheadEncoder>> Create(int width, int height,
                                                                    const Av1Settings& settings,
                                                                    int lookahead);
  ~Av1LookaheadEncoder();
  Av1LookaheadEncoder(const Av1LookaheadEncoder&) = delete;
  Av1LookaheadEncoder& operator=(const Av1LookaheadEncoder&) = delete;
  // Takes the next frame (RGB); returns the units that came out (zero or more, in order).
  ibr::StatusOr<std::vector<std::vector<uint8_t>>> Push(std::span<const uint8_t> rgb);
  // After the last frame: the units still held back.
  ibr::StatusOr<std::vector<std::vector<uint8_t>>> Flush();

 private:
  struct Impl;
  explicit Av1LookaheadEncoder(std::unique_ptr<Impl> impl);
  std::vector<std::vector<uint8_t>> Units();
  std::unique_ptr<Impl> impl_;
};

// Which decoder shows the units: dav1d (faster) for every unit that takes no warp, until a unit
// needs an injected reference, which dav1d's API cannot take; then libaom decodes again the
// units since the last key frame and goes on until the next key frame. Or libaom alone (what
// tests compare with). AV1 decoding is exact: the same pixels either way.
enum class Av1DecoderBackend : uint8_t { kDav1dUntilWarp, kLibaom };

class Av1Decoder {
 public:
  static ibr::StatusOr<std::unique_ptr<Av1Decoder>> Create(
      int width, int height, Av1Layout layout,
      Av1DecoderBackend backend = Av1DecoderBackend::kDav1dUntilWarp);
  ~Av1Decoder();
  Av1Decoder(const Av1Decoder&) = delete;
  Av1Decoder& operator=(const Av1Decoder&) = delete;
  // Decodes one temporal unit to RGB; `warp` must be what the encoder was given for it. Fails
  // kCorrupt (one line) on bytes libaom refuses or a picture of another size or format.
  ibr::StatusOr<std::vector<uint8_t>> Decode(std::span<const uint8_t> unit,
                                             std::span<const uint8_t> warp);
  // A unit coded by an explicit plan: the warp (if any) goes into `warpSlot`.
  ibr::StatusOr<std::vector<uint8_t>> Decode(std::span<const uint8_t> unit,
                                             std::span<const uint8_t> warp, int warpSlot);
  // How many units dav1d showed so far (the others libaom).
  uint64_t FramesByDav1d() const;

 private:
  struct Impl;
  explicit Av1Decoder(std::unique_ptr<Impl> impl);
  // A unit already peeked (`key`: it starts with a key frame).
  ibr::StatusOr<std::vector<uint8_t>> DecodeUnit(std::span<const uint8_t> unit, bool key,
                                                 std::span<const uint8_t> warp, int warpSlot);
  ibr::StatusOr<std::vector<uint8_t>> DecodeByDav1d(std::span<const uint8_t> unit, bool key);
  ibr::Status CatchUp();  // libaom decodes the units dav1d decoded since the key frame
  std::unique_ptr<Impl> impl_;
};

// A 10-bit monochrome plane (an anchor's depth, codec/depth_coder.h) coded by AV1: the first
// frame intra, each later one predicted from the one before by the codec's own search.
class Av1PlaneEncoder {
 public:
  static ibr::StatusOr<std::unique_ptr<Av1PlaneEncoder>> Create(int width, int height,
                                                                int quantizer, int cpuUsed);
  ~Av1PlaneEncoder();
  Av1PlaneEncoder(const Av1PlaneEncoder&) = delete;
  Av1PlaneEncoder& operator=(const Av1PlaneEncoder&) = delete;
  // `plane`: width x height values in 0..1023. `recon` receives what a decoder will rebuild.
  ibr::StatusOr<std::vector<uint8_t>> Encode(std::span<const uint16_t> plane,
                                             std::vector<uint16_t>* recon);

 private:
  struct Impl;
  explicit Av1PlaneEncoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class Av1PlaneDecoder {
 public:
  static ibr::StatusOr<std::unique_ptr<Av1PlaneDecoder>> Create(int width, int height);
  ~Av1PlaneDecoder();
  Av1PlaneDecoder(const Av1PlaneDecoder&) = delete;
  Av1PlaneDecoder& operator=(const Av1PlaneDecoder&) = delete;
  ibr::StatusOr<std::vector<uint16_t>> Decode(std::span<const uint8_t> unit);

 private:
  struct Impl;
  explicit Av1PlaneDecoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace codec
