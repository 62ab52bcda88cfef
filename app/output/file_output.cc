#include "app/output/file_output.h"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace app {

using ibr::Status;
using ibr::StatusCode;

std::string PartialName(const std::string& path) { return path + ".partial"; }

Status Commit(const std::string& path, Status written) {
  const std::string partial = PartialName(path);
  std::error_code ec;
  if (!written.ok()) {
    std::filesystem::remove(partial, ec);
    return written;
  }
  std::filesystem::rename(partial, path, ec);
  if (ec) {
    std::filesystem::remove(partial, ec);
    return Status(StatusCode::kIoError,
                  "cannot rename " + partial + " to " + path + ": " + ec.message());
  }
  return Status::Ok();
}

Status WriteReplacing(const std::string& path,
                      const std::function<Status(const std::string& partial)>& write) {
  return Commit(path, write(PartialName(path)));
}

Status WriteTextReplacing(const std::string& path, const std::string& text) {
  return WriteReplacing(path, [&](const std::string& partial) {
    std::ofstream f(partial, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) return Status(StatusCode::kIoError, "cannot write " + path);
    return Status::Ok();
  });
}

void ReportFileSizeLimitAsError() { std::signal(SIGXFSZ, SIG_IGN); }

}  // namespace app
