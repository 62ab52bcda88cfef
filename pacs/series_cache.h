// Retrieved series on the server's disk, within a size limit (issue 16): a series is fetched
// once (WADO-RS into FOLDER/SERIES_UID.partial, renamed when complete), reused while it fits,
// and the least recently used series are deleted when the total passes the limit. Never sent
// to a client: the server loads it like a DICOM folder.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>

#include "pacs/dicomweb.h"

namespace pacs {

class SeriesCache {
 public:
  SeriesCache(DicomWebClient& client, std::string folder, uint64_t maxBytes)
      : client_(client), folder_(std::move(folder)), maxBytes_(maxBytes) {}
  // The folder holding the series' files, fetched first if it is not here.
  ibr::StatusOr<std::string> Folder(const std::string& study, const std::string& series);

 private:
  void Evict(const std::string& keep);
  DicomWebClient& client_;
  std::string folder_;
  uint64_t maxBytes_;
  std::mutex mutex_;  // one fetch at a time; a second session for the series waits for it
};

}  // namespace pacs
