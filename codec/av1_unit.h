// An AV1 temporal unit stored bare (docs/format.md, VIDC frame layout 2): without its temporal
// delimiter OBU and without the size field of its last OBU, both of which the stored frame's
// own length already implies. Rebuilt exactly before decoding, so any conforming decoder of
// the low-overhead format (every OBU with its size field) reads it.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "ibr/status.h"

namespace codec {

// The unit bare, when it starts with a temporal delimiter, every OBU carries its size and
// FullAv1Unit gives the same bytes back; else nothing (the unit is then stored as it is).
std::optional<std::vector<uint8_t>> BareAv1Unit(std::span<const uint8_t> unit);
// The unit rebuilt from its bare form: the temporal delimiter, then the OBUs with their sizes,
// the last (the first without a size field) with its size restored. kCorrupt on a bare unit
// with no such OBU, a forbidden bit set, or a size past its end.
ibr::StatusOr<std::vector<uint8_t>> FullAv1Unit(std::span<const uint8_t> bare);

}  // namespace codec
