// Loading and writing volumes: NIfTI, NRRD, MetaImage, DICOM series (ITK + GDCM) and VTK XML
// image (.vti). World space is LPS millimetres whatever the format (docs/volumes.md).
#pragma once

#include <string>
#include <vector>

#include "ibr/status.h"
#include "volume/volume.h"

namespace vol {

struct LoadOptions {
  std::string seriesUid;  // DICOM folder holding several series: the one to load
  size_t maxBytes = 0;    // refuse larger volumes before allocating; 0: physical memory
  // LoadVolumeInChild only: a reader that hangs is stopped after this many seconds; 0: by the
  // input's size (ReaderTimeoutSeconds).
  double readerTimeoutSeconds = 0;
};

struct DicomSeriesInfo {
  std::string uid;
  size_t fileCount = 0;
  std::string description;
};

// Loads a file or a DICOM folder. Errors (one line each): kNotFound (missing path),
// kUnsupported (not a volume, 2D, 4D, multi-component), kCorrupt (truncated or damaged data),
// kTooLarge (refused before allocating), kInvalidArgument (a DICOM folder with several series
// and no or a wrong seriesUid; the message lists them). The range is computed and float data
// cleaned of NaN/Inf (Volume::UpdateRange).
ibr::StatusOr<Volume> LoadVolume(const std::string& path, const LoadOptions& options = {});
ibr::StatusOr<std::vector<DicomSeriesInfo>> ListDicomSeries(const std::string& folder);

// Writes by extension: .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd (ITK), .vti (VTK).
ibr::Status WriteVolume(const Volume& volume, const std::string& path);
// Writes one DICOM series (a slice per file, CT modality) into `folder`.
ibr::Status WriteDicomSeries(const Volume& volume, const std::string& folder,
                             const std::string& seriesUid, const std::string& description);

}  // namespace vol
