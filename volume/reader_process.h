// Reading untrusted files in a child process: GDCM, ITK, nifti and VTK's readers assert or
// crash on some hostile bytes (issue 14: a single-frame RT Dose ends the process in a GDCM
// assertion), and an abort in the GUI or the server must not end them. The child is `helper`
// re-executed (a program whose main() first calls RunVolumeReaderChild, usually this one:
// /proc/self/exe); it loads with LoadVolume / ListDicomSeries and sends the result back
// through a pipe. A child that dies gives a one-line error naming the file and the signal; one
// that takes longer than the timeout is killed and gives one too.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "volume/surface_mesh.h"
#include "volume/volume_io.h"

namespace vol {

ibr::StatusOr<Volume> LoadVolumeInChild(const std::string& helper, const std::string& path,
                                        const LoadOptions& options = {});
// LoadSurfaceMesh in the child: VTK's OBJ, PLY and legacy readers crash on some hostile bytes
// (mesh_fuzz found all three).
ibr::StatusOr<SurfaceMesh> LoadSurfaceMeshInChild(const std::string& helper,
                                                  const std::string& path);
ibr::StatusOr<std::vector<DicomSeriesInfo>> ListDicomSeriesInChild(const std::string& helper,
                                                                   const std::string& folder,
                                                                   double timeoutSeconds = 0);

// The time a reader gets for `path` (a file, or a folder's files): 30 s and 1 s per 4 MiB, at
// most an hour, so a reader that hangs on a small hostile file is stopped within half a minute
// (volume_fuzz found MetaIO headers that loop for ever) while a Visible-Human-scale series of
// about 1 GB still has five minutes.
double ReaderTimeoutSeconds(const std::string& path);

// This program (/proc/self/exe).
std::string ThisProgram();
// The program that reads: `ibrac-reader` beside this program when it is there and executable
// (it starts in a fraction of ibrac's time), else this program.
std::string ReaderProgram();

// At the start of main(): when argv is the child's (`--ibrac-volume-reader ...`), reads, writes
// the result to file descriptor 3 and returns the exit code; else nullopt.
std::optional<int> RunVolumeReaderChild(int argc, char** argv);

}  // namespace vol
