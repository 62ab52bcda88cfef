#include "volume/volume_io.h"

#include <filesystem>

#include "volume/volume_io_internal.h"

namespace vol {

using ibr::Status;
using ibr::StatusCode;
namespace fs = std::filesystem;

ibr::StatusOr<Volume> LoadVolume(const std::string& path, const LoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status(StatusCode::kNotFound, path + ": no such file or folder");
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
