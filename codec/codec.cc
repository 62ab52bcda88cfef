// The codec library: bit-exact serialization. Its plane coders, residual coder and archive
// container arrive with issue 4; until then it holds only the format version below.
#include "codec/codec.h"

namespace codec {
int FormatVersion() { return kFormatVersion; }
}  // namespace codec
