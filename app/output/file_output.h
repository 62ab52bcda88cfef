// Output files appear under their name only when complete: a full disk, a file-size limit or a
// crash leaves no half-written file behind a name a user trusts, and an existing file is kept
// until its replacement is whole (issue 14). Write to PartialName(path), then Commit.
#pragma once

#include <functional>
#include <string>

#include "ibr/status.h"

namespace app {

std::string PartialName(const std::string& path);  // path + ".partial"

// Renames PartialName(path) over `path` when `written` is ok; else removes the partial file
// and returns `written`.
ibr::Status Commit(const std::string& path, ibr::Status written);

// `write` writes the partial file it is given; then Commit.
ibr::Status WriteReplacing(const std::string& path,
                           const std::function<ibr::Status(const std::string& partial)>& write);
ibr::Status WriteTextReplacing(const std::string& path, const std::string& text);

// At the start of main(): a file-size limit (RLIMIT_FSIZE) makes write() fail with EFBIG, a
// clean error, instead of ending the process with SIGXFSZ.
void ReportFileSizeLimitAsError();

}  // namespace app
