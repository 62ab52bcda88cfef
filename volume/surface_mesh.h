// Surfaces R_M renders with the volume (docs/surfaces.md): triangle meshes in world LPS mm, each
// with a colour and an opacity, from files (VTK's readers), isosurfaces of the volume and one
// surface per label of a label map (VTK's flying edges). No VTK type appears here: the VTK code
// is in surface_io_vtk.cc alone.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ibr/status.h"
#include "ibr/vec.h"
#include "volume/volume.h"

namespace vol {

struct SurfaceMesh {
  std::string name;
  std::vector<std::array<float, 3>> vertices;  // world LPS mm
  std::vector<std::array<float, 3>> normals;   // per vertex, unit (or zero where undefined)
  std::vector<std::array<uint32_t, 3>> triangles;
  std::array<float, 3> colour{0.9f, 0.35f, 0.3f};  // linear [0, 1]
  float opacity = 1.0f;                            // (0, 1]
  ibr::Box3 Bounds() const;
};

// Checks indices, finite coordinates, colour and opacity; an empty mesh is an error (a label or
// isovalue that produced nothing is reported, not rendered as nothing).
ibr::Status ValidateSurface(const SurfaceMesh& mesh);

// Area-weighted vertex normals (a triangle's cross product added to its three corners).
void ComputeVertexNormals(SurfaceMesh* mesh);

// A mesh file: STL, PLY, OBJ, VTK PolyData (.vtp) or legacy VTK (.vtk), triangulated. Its
// coordinates are taken as LPS mm unless the file's first 1024 bytes say "SPACE=RAS" (3D
// Slicer's header comment), then x and y are negated.
ibr::StatusOr<SurfaceMesh> LoadSurfaceMesh(const std::string& path);

// The isosurface of the volume at a data value (flying edges on the voxel grid, then the
// volume's world-from-voxel transform: LPS mm, any direction or shear).
ibr::StatusOr<SurfaceMesh> ExtractIsosurface(const Volume& volume, double value);

// One surface per non-zero label of an integer label map (discrete flying edges), each
// coloured from a fixed palette by its label; at most 256 labels.
ibr::StatusOr<std::vector<SurfaceMesh>> ExtractLabelSurfaces(const Volume& labels);

// "FILE[:colour]" as the command line gives it: colour a name (red, green, blue, yellow, white,
// bone, vessel, tumour) or #rrggbb, optional "@opacity" after it (e.g. "liver.stl:#c08040@0.6").
struct SurfaceSpec {
  std::string path;
  std::array<float, 3> colour{0.9f, 0.35f, 0.3f};
  float opacity = 1.0f;
  bool colourGiven = false;
};
ibr::StatusOr<SurfaceSpec> ParseSurfaceSpec(const std::string& text);

}  // namespace vol
