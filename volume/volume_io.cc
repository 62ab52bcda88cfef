#include "volume/volume_io.h"

#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include "volume/volume_io_internal.h"

namespace vol {

using ibr::Status;
using ibr::StatusCode;
namespace fs = std::filesystem;

namespace {

// Readers built on znzlib accept a truncated gzip stream and return zero-filled voxels, a silent
// wrong picture. So every .gz is inflated once here and must end with a valid CRC and length,
// member after member, with nothing left over.
Status CheckGzipIntegrity(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status(StatusCode::kIoError, "cannot open");
  z_stream z{};
  if (inflateInit2(&z, 15 + 16) != Z_OK) {
    std::fclose(f);
    return Status(StatusCode::kInternal, "zlib init failed");
  }
  std::vector<unsigned char> in(1 << 16), out(1 << 18);
  int rc = Z_OK;
  bool ended = false;  // the last member ended exactly
  Status result = Status::Ok();
  while (result.ok()) {
    if (z.avail_in == 0) {
      size_t n = std::fread(in.data(), 1, in.size(), f);
      if (n == 0) break;
      z.next_in = in.data();
      z.avail_in = static_cast<uInt>(n);
    }
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc == Z_STREAM_END) {
      ended = true;
      inflateReset(&z);  // a following member, if any
    } else if (rc == Z_OK || rc == Z_BUF_ERROR) {
      if (z.total_in > 0 || z.avail_in > 0) ended = false;
    } else {
      result = Status(StatusCode::kCorrupt, "gzip data is corrupt (" +
                                                std::string(z.msg ? z.msg : "bad stream") + ")");
    }
  }
  inflateEnd(&z);
  std::fclose(f);
  if (result.ok() && !ended)
    result = Status(StatusCode::kCorrupt, "gzip data is truncated");
  return result;
}

}  // namespace

ibr::StatusOr<Volume> LoadVolume(const std::string& path, const LoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status(StatusCode::kNotFound, path + ": no such file or folder");
  if (path.ends_with(".gz")) {
    Status gz = CheckGzipIntegrity(path);
    if (!gz.ok()) return Status(gz.code(), path + ": " + gz.message());
  }
  bool vti = path.ends_with(".vti");
  auto v = vti ? LoadVolumeVti(path, options) : LoadVolumeItk(path, options);
  if (!v.ok()) return Status(v.status().code(), path + ": " + v.status().message());
  v->UpdateRange();
  return v;
}

ibr::Status WriteVolume(const Volume& volume, const std::string& path) {
  if (path.ends_with(".vti")) return WriteVolumeVti(volume, path);
  for (const char* ext : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd"})
    if (path.ends_with(ext)) return WriteVolumeItk(volume, path);
  return Status(StatusCode::kInvalidArgument,
                "cannot tell the format of " + path + " (.nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, .vti)");
}

}  // namespace vol
