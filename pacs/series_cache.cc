#include "pacs/series_cache.h"

#include <algorithm>
#include <filesystem>
#include <vector>

namespace pacs {

namespace fs = std::filesystem;
using ibr::Status;
using ibr::StatusCode;

namespace {
uint64_t FolderBytes(const fs::path& p) {
  uint64_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(p, ec))
    if (e.is_regular_file(ec)) n += e.file_size(ec);
  return n;
}
}  // namespace

ibr::StatusOr<std::string> SeriesCache::Folder(const std::string& study,
                                               const std::string& series) {
  std::lock_guard lock(mutex_);
  const fs::path done = fs::path(folder_) / series;
  std::error_code ec;
  if (fs::is_directory(done, ec)) {
    fs::last_write_time(done, fs::file_time_type::clock::now(), ec);  // recently used
    return done.string();
  }
  const fs::path partial = fs::path(folder_) / (series + ".partial");
  fs::remove_all(partial, ec);
  if (!fs::create_directories(partial, ec) && ec)
    return Status(StatusCode::kIoError, "cannot create " + partial.string() + ": " + ec.message());
  auto files = client_.RetrieveSeries(study, series, partial.string());
  if (!files.ok()) {
    fs::remove_all(partial, ec);
    return files.status();
  }
  fs::rename(partial, done, ec);
  if (ec)
    return Status(StatusCode::kIoError, "cannot rename " + partial.string() + ": " + ec.message());
  Evict(series);
  return done.string();
}

void SeriesCache::Evict(const std::string& keep) {
  struct Entry {
    fs::path path;
    fs::file_time_type used;
    uint64_t bytes;
  };
  std::vector<Entry> entries;
  uint64_t total = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder_, ec)) {
    if (!e.is_directory(ec) || e.path().extension() == ".partial") continue;
    Entry x{e.path(), fs::last_write_time(e.path(), ec), FolderBytes(e.path())};
    total += x.bytes;
    if (e.path().filename() != keep) entries.push_back(std::move(x));
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.used < b.used; });
  for (const Entry& e : entries) {
    if (total <= maxBytes_) break;
    fs::remove_all(e.path, ec);
    total -= e.bytes;
  }
}

}  // namespace pacs
