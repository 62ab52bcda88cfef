// Image quality: PSNR between two final images (RGB, 8 bits), as every report of ours uses it.
#pragma once

#include "ibr/frame.h"

namespace ibr {
// 10 log10(255^2 / MSE) over the R, G and B of every pixel; +inf for identical images.
double Psnr(const Frame& a, const Frame& b);
}  // namespace ibr
