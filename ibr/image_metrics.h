// Image quality: PSNR between two final images (RGB, 8 bits), as every report of ours uses it,
// and the pixels a prediction lost to the background.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "ibr/frame.h"
#include "ibr/image_based_renderer.h"
#include "ibr/status.h"

namespace ibr {
// 10 log10(255^2 / MSE) over the R, G and B of every pixel; +inf for identical images.
double Psnr(const Frame& a, const Frame& b);
// The largest difference of one channel (R, G or B) between two frames of one size.
int MaxChannelError(const Frame& a, const Frame& b);

// Pixels R_I called definite misses (shown as background) where the full render `truth` shows
// something: an R, G or B above `minChannel` (DESIGN.md rule 2: should be zero).
uint64_t LostToBackground(const std::vector<PixelClass>& classes, const Frame& truth,
                          int minChannel = 40);

// The colour of `reference` where the walk's hint of target pixel (x, y) (a target-camera depth,
// ExtractedImage::hints) projects, when that lands on a stored surface: what a possible hit is
// filled with before its residual (the preview, the video coding's warp). False otherwise.
bool ColorAtHint(const Frame& reference, const Camera& target, int x, int y, float hint,
                 Rgba8* color);

// The extracted image as a client previews it before the residual arrives. A possible hit takes
// the colour of `reference` (the I-frame it was predicted from, if given) where the walk's hint
// (a target-camera depth) projects, when that lands on a stored surface; else the colour of
// `previous` (the frame the client shows now, if given; any size) at the same place in the
// image; else, in scanline order, that of its nearest neighbour to the left (or above).
Frame FillPossibleHits(const ExtractedImage& extracted, const Frame* reference = nullptr,
                       const Frame* previous = nullptr);

// A coarse pass of a preview: `camera` with every side divided by `step` (rounded up; the same
// pose and vertical field of view), and its image enlarged back to `camera`, each coarse pixel
// covering step x step pixels (colour only; the depth is the background's).
CameraPose CoarsePose(const Camera& camera, int step);
Frame Enlarged(const Frame& coarse, const Camera& camera, int step);
// A preview of `camera` by `preview` (any camera): with `step` above 1 its coarse pass, enlarged;
// else `preview(camera)` itself.
StatusOr<Frame> CoarsePreview(const Camera& camera, int step,
                              const std::function<StatusOr<Frame>(const Camera&)>& preview);
}  // namespace ibr
