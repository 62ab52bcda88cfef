// The codec: bit-exact serialization of I-frames and residuals (docs/format.md, issue 4).
#pragma once

namespace codec {
inline constexpr int kFormatVersion = 1;
int FormatVersion();
}  // namespace codec
