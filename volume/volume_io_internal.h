// Per-library entry points of volume I/O (ITK and VTK sides), joined by volume_io.cc.
#pragma once

#include "volume/volume_io.h"

namespace vol {
ibr::StatusOr<Volume> LoadVolumeItk(const std::string& path, const LoadOptions& options);
ibr::Status WriteVolumeItk(const Volume& v, const std::string& path);
ibr::StatusOr<Volume> LoadVolumeVti(const std::string& path, const LoadOptions& options);
ibr::Status WriteVolumeVti(const Volume& v, const std::string& path);
}  // namespace vol
