// Fuzz target: the mesh readers (VTK's STL, PLY, OBJ, VTP, legacy VTK, then our checks) as
// ibrac runs them, in the child reader (vol::LoadSurfaceMeshInChild with ibrac-reader): VTK's
// OBJ, PLY and legacy readers crash on some of these inputs (the corpus keeps three), and that
// must end the child, never this process. The first byte picks the format, the rest is the file.
// Any input loads a valid mesh or gives an error: never a crash or a hang.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "volume/reader_process.h"
#include "volume/surface_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {".stl", ".ply", ".obj", ".vtp", ".vtk"};
  const char* ext = kExt[data[0] % 5];
  std::string file = (std::filesystem::temp_directory_path() /
                      ("ibrac_mesh_fuzz_" + std::to_string(getpid()) + ext))
                         .string();
  {
    std::ofstream f(file, std::ios::binary);
    f.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  auto mesh = vol::LoadSurfaceMeshInChild(IBRAC_READER, file);
  if (mesh.ok() && !vol::ValidateSurface(*mesh).ok()) std::abort();  // loaded means valid
  std::filesystem::remove(file);
  return 0;
}
