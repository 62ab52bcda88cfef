#include "app/remote/remote_catalog.h"

#include <cstdlib>
#include <filesystem>

#include <fmt/core.h>

namespace app {

using ibr::Status;
using ibr::StatusCode;

namespace {

std::string DefaultCache() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  const std::string base =
      xdg && *xdg ? xdg : std::string(home && *home ? home : "/tmp") + "/.cache";
  return base + "/ibrac/pacs";
}

}  // namespace

ibr::StatusOr<std::unique_ptr<Catalog>> Catalog::Create(const ServeOptions& o,
                                                        SessionHeader session) {
  std::unique_ptr<Catalog> c(new Catalog());
  c->options_ = o;
  c->session_ = std::move(session);
  if (!o.scene.volume.empty()) {
    c->fileNames_ = {o.scene.volume};
    c->fileNames_.insert(c->fileNames_.end(), o.moreVolumes.begin(), o.moreVolumes.end());
  }
  if (c->fileNames_.empty() && o.pacs.url.empty())
    return Status(StatusCode::kInvalidArgument, "serve needs a volume or --pacs URL");
  for (const std::string& v : c->fileNames_) {
    auto served = c->Load(v);
    if (!served.ok()) return served.status();  // names the file
    fmt::print("volume {}: {} ({}x{} frames)\n", c->files_.size(), v, (*served)->header.width,
               (*served)->header.height);
    c->files_.push_back(std::move(*served));
  }
  if (o.pacs.url.empty()) return c;
  auto client = pacs::DicomWebClient::Create(o.pacs);
  if (!client.ok()) return client.status();
  c->pacs_ = std::move(*client);
  auto studies = c->pacs_->ListStudies();  // reachable, and the credentials work
  if (!studies.ok()) return studies.status();
  const std::string folder = o.pacsCache.empty() ? DefaultCache() : o.pacsCache;
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) return Status(StatusCode::kIoError, "cannot create " + folder + ": " + ec.message());
  c->cache_ = std::make_unique<pacs::SeriesCache>(*c->pacs_, folder, o.pacsCacheMb << 20);
  fmt::print("PACS {}: {} studies (cache {}, at most {} MiB)\n", o.pacs.url, studies->size(),
             folder, o.pacsCacheMb);
  return c;
}

ibr::StatusOr<std::shared_ptr<const Served>> Catalog::Load(const std::string& path) {
  SceneOptions so = options_.scene;
  so.volume = path;
  auto scene = PrepareScene(so);
  if (!scene.ok()) return scene.status();
  codec::ArchiveHeader header = session_(*scene);
  return std::make_shared<const Served>(Served{std::move(*scene), std::move(header)});
}

ibr::StatusOr<std::shared_ptr<const Served>> Catalog::Open(const codec::Hello& hello) {
  if (!hello.series.empty()) {
    if (!pacs_) return Status(StatusCode::kNotFound, "this server has no PACS");
    return OpenSeries(hello.series);
  }
  if (hello.volume >= files_.size())
    return Status(StatusCode::kNotFound,
                  files_.empty() ? fmt::format("no volume {}: this server has only its PACS's "
                                               "series (open one by its UID)",
                                               hello.volume)
                                 : fmt::format("no volume {}: this server has {} (0..{})",
                                               hello.volume, files_.size(), files_.size() - 1));
  return files_[hello.volume];
}

ibr::StatusOr<std::shared_ptr<const Served>> Catalog::OpenSeries(const std::string& uid) {
  std::lock_guard lock(mutex_);
  for (auto it = loaded_.begin(); it != loaded_.end(); ++it)
    if (it->first == uid) {
      loaded_.splice(loaded_.begin(), loaded_, it);  // most recently used
      return it->second;
    }
  auto study = pacs_->StudyOfSeries(uid);
  if (!study.ok()) return study.status();
  auto folder = cache_->Folder(*study, uid);
  if (!folder.ok()) return folder.status();
  auto served = Load(*folder);
  if (!served.ok())
    return Status(served.status().code(), "series " + uid + ": " + served.status().message());
  fmt::print("series {} loaded ({}x{} frames)\n", uid, (*served)->header.width,
             (*served)->header.height);
  std::fflush(stdout);
  loaded_.emplace_front(uid, *served);
  // Forget the least recently used that no session holds, beyond the limit.
  size_t kept = 0;
  for (auto it = loaded_.begin(); it != loaded_.end();) {
    if (++kept > static_cast<size_t>(options_.pacsLoaded) && it->second.use_count() == 1)
      it = loaded_.erase(it);
    else
      ++it;
  }
  return *served;
}

ibr::StatusOr<std::vector<codec::StudyEntry>> Catalog::Studies() {
  std::vector<codec::StudyEntry> out;
  if (!files_.empty()) {
    codec::StudyEntry files;
    files.description = "volume files";
    for (size_t i = 0; i < files_.size(); ++i)
      files.series.push_back({"", static_cast<int>(i), "",
                              std::filesystem::path(fileNames_[i]).filename().string(), 0});
    out.push_back(std::move(files));
  }
  if (!pacs_) return out;
  auto studies = pacs_->ListStudies();
  if (!studies.ok()) return studies.status();
  out.insert(out.end(), studies->begin(), studies->end());
  return out;
}

}  // namespace app
