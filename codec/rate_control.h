// Frame-level rate control of the low-delay video coding (`--bitrate`): the AV1 quantizer of each
// frame chosen so that the frames' bytes follow a budget per frame (a bit rate at a nominal
// frame rate), from the bytes the previous frames took. Encoder side only: the decoder reads
// each frame's quantizer from its bitstream, so decoding stays exact whatever this decides.
#pragma once

#include <cstddef>

namespace codec {

class RateController {
 public:
  // `targetBytes` per frame (> 0); `quantizer` to start from (AV1's 0..63 scale).
  RateController(double targetBytes, int quantizer);
  int quantizer() const { return quantizer_; }
  // After each frame: its bytes (colour and depth); `key` for an intra frame, whose size says
  // little about the next frames' and only goes to the bucket.
  void Update(size_t bytes, bool key);

 private:
  double target_;
  double average_ = 0;  // recent predicted frames' bytes at quantizer_ (exponential average)
  double bucket_ = 0;   // bytes spent above the budget so far (below it: negative)
  int quantizer_;
  bool seen_ = false;
};

}  // namespace codec
