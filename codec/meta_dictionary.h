// The fixed zlib dictionary of the video coding's META (codec/meta_dictionary.cc).
#pragma once

#include <string_view>

namespace codec {
extern const std::string_view kMetaDictionary;
}  // namespace codec
