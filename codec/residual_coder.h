// Coders of the residual: the RGB of every possible-hit pixel in scanline order, no addresses.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "codec/entropy.h"
#include "ibr/frame.h"

namespace codec {

enum class ResidualCoder : uint8_t {
  // The paper's choice: the samples as they are, deflated (gzip's algorithm).
  kRawZlib = 1,
  // Each sample predicted (MED) from its left, upper and upper-left neighbours in the final
  // image, which the decoder already holds when it reaches that pixel (scanline order), the
  // differences in a reversible colour transform, channel-planar, zstd.
  kPredictedZstd = 2,
};

// The registry every call site uses: each coder's id (as stored) and name (as the CLI spells
// it, `--residual-coder`). What the encoder writes unless told otherwise: kDefaultResidualCoder.
struct ResidualCoderInfo {
  ResidualCoder id;
  const char* name;
};
inline constexpr ResidualCoderInfo kResidualCoders[] = {
    {ResidualCoder::kRawZlib, "raw-zlib"}, {ResidualCoder::kPredictedZstd, "predicted-zstd"}};
inline constexpr ResidualCoder kDefaultResidualCoder = ResidualCoder::kPredictedZstd;
// nullopt for an id or a name no coder has.
std::optional<ResidualCoder> ResidualCoderFromId(uint8_t id);
std::optional<ResidualCoder> ResidualCoderFromName(std::string_view name);
const char* ResidualCoderName(ResidualCoder coder);
// "raw-zlib or predicted-zstd", for messages.
std::string ResidualCoderNames();

// `extracted` is the extracted image (hits and misses filled); `order` the possible-hit pixels
// in scanline order; `samples` their RGB (3 bytes each).
std::vector<uint8_t> EncodeResidual(const ibr::Frame& extracted, std::span<const uint32_t> order,
                                    std::span<const uint8_t> samples, ResidualCoder coder);
// Rebuilds the samples (3 bytes per pixel of `order`). Fails kCorrupt on a damaged stream.
ibr::Status DecodeResidual(std::span<const uint8_t> data, ResidualCoder coder,
                           const ibr::Frame& extracted, std::span<const uint32_t> order,
                           std::vector<uint8_t>* samples);

}  // namespace codec
