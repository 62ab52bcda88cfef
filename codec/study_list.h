// The study list a server offers (protocol 3, STDY; docs/protocol.md): the studies a client may
// open, with their series, as the PACS describes them (or one entry per volume file the server
// was started with). JSON text, bounded; it carries patient data, so it travels only over an
// authenticated session (TLS recommended).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ibr/status.h"

namespace codec {

struct SeriesEntry {
  std::string uid;  // Series Instance UID; empty for a volume file (open it by `index`)
  int index = -1;   // a volume file's index on the server, else -1
  std::string modality, description;
  uint32_t instances = 0;  // files (slices) in the series; 0 unknown
};

struct StudyEntry {
  std::string uid;  // Study Instance UID; empty for volume files
  std::string patientName, patientId, studyDate, description, modalities;
  std::vector<SeriesEntry> series;
};

inline constexpr size_t kMaxStudyListBytes = 16u << 20;

std::vector<uint8_t> EncodeStudyList(const std::vector<StudyEntry>& studies);
// Fails kCorrupt with one line on text that is not such a list (or is larger than the bound).
ibr::StatusOr<std::vector<StudyEntry>> ParseStudyList(std::span<const uint8_t> payload);

}  // namespace codec
