// ibrac-reader: the child process that reads volume and mesh files for ibrac and ibrac-gui
// (vol::LoadVolumeInChild, vol::LoadSurfaceMeshInChild). It links the loaders alone (ITK, VTK's
// readers, no Qt, FFmpeg, libaom or network), so it starts in a fraction of the time the whole
// ibrac binary takes (docs/benchmarks.md, "Reading in a child process").
#include <cstdio>

#include "volume/reader_process.h"

int main(int argc, char** argv) {
  if (auto child = vol::RunVolumeReaderChild(argc, argv)) return *child;
  std::fprintf(stderr, "ibrac-reader: the file reader of ibrac and ibrac-gui, not a command\n");
  return 2;
}
