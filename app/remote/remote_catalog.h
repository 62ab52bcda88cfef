// What `ibrac serve` offers (issue 16): the volume files it was started with, loaded before it
// listens and opened by index, and with --pacs the PACS's series, listed from QIDO-RS each time
// a client asks, retrieved (WADO-RS, into the server's disk cache) and loaded when a client
// first opens one by its Series Instance UID. Loaded series stay in memory while sessions use
// them, up to ServeOptions::pacsLoaded more.
#pragma once

#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "app/remote/remote.h"
#include "codec/net_message.h"
#include "codec/study_list.h"
#include "pacs/series_cache.h"

namespace app {

struct Served {
  Scene scene;
  codec::ArchiveHeader header;
};

class Catalog {
 public:
  // `session` gives the header a session streams for a loaded scene (the coding's fields).
  using SessionHeader = std::function<codec::ArchiveHeader(const Scene&)>;
  // Loads the files and checks the PACS answers; fails with one line.
  static ibr::StatusOr<std::unique_ptr<Catalog>> Create(const ServeOptions& options,
                                                        SessionHeader session);
  // The scene a HELO names (by series or index); the error is a line for the client.
  ibr::StatusOr<std::shared_ptr<const Served>> Open(const codec::Hello& hello);
  ibr::StatusOr<std::vector<codec::StudyEntry>> Studies();

 private:
  Catalog() = default;
  ibr::StatusOr<std::shared_ptr<const Served>> OpenSeries(const std::string& uid);
  ibr::StatusOr<std::shared_ptr<const Served>> Load(const std::string& path);
  ServeOptions options_;
  SessionHeader session_;
  std::vector<std::string> fileNames_;
  std::vector<std::shared_ptr<const Served>> files_;
  std::unique_ptr<pacs::DicomWebClient> pacs_;
  std::unique_ptr<pacs::SeriesCache> cache_;
  std::mutex mutex_;  // the loaded series; one PACS series loads at a time
  std::list<std::pair<std::string, std::shared_ptr<const Served>>> loaded_;  // newest first
};

}  // namespace app
