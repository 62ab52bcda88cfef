// Every VTK call for surfaces: mesh readers, flying edges, discrete flying edges. The only
// translation unit of volume/ besides volume_io_vti.cc that includes VTK.
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkDiscreteFlyingEdges3D.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkSTLReader.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkWindowedSincPolyDataFilter.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "volume/surface_mesh.h"

namespace vol {

using ibr::Status;
using ibr::StatusCode;
using ibr::StatusOr;

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Whether the file's head names RAS coordinates (3D Slicer writes "SPACE=RAS" or "SPACE=LPS").
bool SaysRas(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return head.find("SPACE=RAS") != std::string::npos;
}

// VTK's OBJ reader reads a written "nan" or "inf" coordinate as 0, a silently wrong vertex:
// the vertex lines ("v x y z [w]") are checked first. The line of the first bad one, else 0.
size_t FirstNonFiniteObjVertex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (size_t number = 1; std::getline(in, line); ++number) {
    if (line.size() < 2 || line[0] != 'v' || (line[1] != ' ' && line[1] != '\t')) continue;
    const char* p = line.c_str() + 1;
    for (int c = 0; c < 3; ++c) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || !std::isfinite(v)) return number;
      p = end;
    }
  }
  return 0;
}

vtkSmartPointer<vtkPolyData> ReadPolyData(const std::string& path, const std::string& ext) {
  auto run = [](auto reader, const std::string& p) -> vtkSmartPointer<vtkPolyData> {
    reader->SetFileName(p.c_str());
    reader->Update();
    return reader->GetOutput();
  };
  if (ext == ".stl") return run(vtkSmartPointer<vtkSTLReader>::New(), path);
  if (ext == ".ply") return run(vtkSmartPointer<vtkPLYReader>::New(), path);
  if (ext == ".obj") return run(vtkSmartPointer<vtkOBJReader>::New(), path);
  if (ext == ".vtp") {
    auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    if (!r->CanReadFile(path.c_str())) return nullptr;
    return run(r, path);
  }
  if (ext == ".vtk") {
    auto r = vtkSmartPointer<vtkPolyDataReader>::New();
    r->SetFileName(path.c_str());
    if (!r->IsFilePolyData()) return nullptr;
    return run(r, path);
  }
  return nullptr;
}

// The triangles of `poly` (polygons and strips triangulated; lines and vertices dropped), its
// points through `worldFromPoint`; no normals yet (the caller computes them once, on the
// surfaces it keeps).
template <typename Transform>
StatusOr<SurfaceMesh> ToMesh(vtkPolyData* poly, const Transform& worldFromPoint) {
  vtkNew<vtkTriangleFilter> tri;
  tri->SetInputData(poly);
  tri->PassLinesOff();
  tri->PassVertsOff();
  tri->Update();
  vtkPolyData* out = tri->GetOutput();
  SurfaceMesh mesh;
  const vtkIdType n = out->GetNumberOfPoints();
  if (n > (vtkIdType{1} << 31))
    return Status(StatusCode::kInvalidArgument, "surface: too many points");
  mesh.vertices.resize(static_cast<size_t>(n));
  for (vtkIdType i = 0; i < n; ++i) {
    double p[3];
    out->GetPoint(i, p);
    const Vec3 w = worldFromPoint(Vec3(p[0], p[1], p[2]));
    mesh.vertices[static_cast<size_t>(i)] = {static_cast<float>(w.x), static_cast<float>(w.y),
                                             static_cast<float>(w.z)};
  }
  vtkCellArray* polys = out->GetPolys();
  mesh.triangles.reserve(static_cast<size_t>(polys->GetNumberOfCells()));
  vtkIdType count = 0;
  const vtkIdType* ids = nullptr;
  for (polys->InitTraversal(); polys->GetNextCell(count, ids);)
    if (count == 3)
      mesh.triangles.push_back({static_cast<uint32_t>(ids[0]), static_cast<uint32_t>(ids[1]),
                                static_cast<uint32_t>(ids[2])});
  return mesh;
}

// The volume's voxels as VTK image data on the voxel grid (origin 0, spacing 1), copied.
vtkSmartPointer<vtkImageData> VoxelImage(const Volume& volume) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  const auto& d = volume.dims();
  image->SetDimensions(d[0], d[1], d[2]);
  const int vtkType = volume.type() == ScalarType::kUInt8    ? VTK_UNSIGNED_CHAR
                      : volume.type() == ScalarType::kInt16  ? VTK_SHORT
                      : volume.type() == ScalarType::kUInt16 ? VTK_UNSIGNED_SHORT
                                                             : VTK_FLOAT;
  image->AllocateScalars(vtkType, 1);
  std::copy_n(static_cast<const uint8_t*>(volume.raw()), volume.ByteSize(),
              static_cast<uint8_t*>(image->GetScalarPointer()));
  return image;
}

constexpr std::array<std::array<float, 3>, 8> kPalette{{{0.90f, 0.35f, 0.30f},
                                                        {0.35f, 0.75f, 0.40f},
                                                        {0.35f, 0.50f, 0.90f},
                                                        {0.95f, 0.80f, 0.30f},
                                                        {0.75f, 0.40f, 0.85f},
                                                        {0.30f, 0.80f, 0.85f},
                                                        {0.95f, 0.60f, 0.35f},
                                                        {0.85f, 0.85f, 0.80f}}};

}  // namespace

StatusOr<SurfaceMesh> LoadSurfaceMesh(const std::string& path) {
  vtkObject::GlobalWarningDisplayOff();  // errors come back through our Status instead
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Status(StatusCode::kNotFound, "surface: cannot read " + path);
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  if (ext != ".stl" && ext != ".ply" && ext != ".obj" && ext != ".vtp" && ext != ".vtk")
    return Status(StatusCode::kInvalidArgument,
                  "surface: " + path + ": not a mesh file (.stl, .ply, .obj, .vtp, .vtk)");
  if (ext == ".obj")
    if (const size_t line = FirstNonFiniteObjVertex(path))
      return Status(StatusCode::kInvalidArgument, "surface: " + path + ": the vertex on line " +
                                                      std::to_string(line) +
                                                      " is not three finite numbers");
  vtkSmartPointer<vtkPolyData> poly = ReadPolyData(path, ext);
  if (!poly || poly->GetNumberOfPoints() == 0)
    return Status(StatusCode::kInvalidArgument, "surface: " + path + ": no triangles read");
  const bool ras = SaysRas(path);
  auto mesh = ToMesh(poly, [ras](Vec3 p) { return ras ? Vec3(-p.x, -p.y, p.z) : p; });
  if (!mesh.ok()) return mesh.status();
  mesh->name = std::filesystem::path(path).filename().string();
  ComputeVertexNormals(&*mesh);
  IBR_RETURN_IF_ERROR(ValidateSurface(*mesh));
  return mesh;
}

StatusOr<SurfaceMesh> ExtractIsosurface(const Volume& volume, double value) {
  if (!std::isfinite(value))
    return Status(StatusCode::kInvalidArgument, "isosurface: the value must be finite");
  vtkNew<vtkFlyingEdges3D> fe;
  fe->SetInputData(VoxelImage(volume));
  fe->SetValue(0, value);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  fe->Update();
  const Affine3 worldFromVoxel = volume.geometry().WorldFromVoxel();
  auto mesh = ToMesh(fe->GetOutput(), worldFromVoxel);
  if (!mesh.ok()) return mesh.status();
  if (mesh->triangles.empty())
    return Status(StatusCode::kInvalidArgument, "isosurface: nothing at value " +
                                                    std::to_string(value) + " (data range " +
                                                    std::to_string(volume.minValue()) + " .. " +
                                                    std::to_string(volume.maxValue()) + ")");
  ComputeVertexNormals(&*mesh);
  mesh->name = "isosurface " + std::to_string(value);
  mesh->colour = {0.93f, 0.88f, 0.80f};
  return mesh;
}

StatusOr<std::vector<SurfaceMesh>> ExtractLabelSurfaces(const Volume& labels) {
  if (labels.type() == ScalarType::kFloat32)
    return Status(StatusCode::kInvalidArgument, "labels: a label map holds integers, not floats");
  std::map<int, size_t> present;
  DispatchScalar(labels.type(), const_cast<void*>(labels.raw()), [&](const auto* data) {
    for (size_t i = 0; i < labels.VoxelCount(); ++i)
      if (data[i] != 0) ++present[static_cast<int>(data[i])];
  });
  if (present.empty()) return Status(StatusCode::kInvalidArgument, "labels: no label but 0");
  if (present.size() > 256)
    return Status(StatusCode::kInvalidArgument,
                  "labels: " + std::to_string(present.size()) + " labels, at most 256");
  vtkNew<vtkDiscreteFlyingEdges3D> fe;
  fe->SetInputData(VoxelImage(labels));
  int n = 0;
  for (const auto& [label, count] : present) fe->SetValue(n++, label);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOn();  // the label of every triangle's points
  // Discrete flying edges gives the voxels' staircase; a windowed-sinc filter (Taubin) smooths
  // it without shrinking the shape, as segmentation viewers do (3D Slicer's default). The
  // label scalars pass through.
  vtkNew<vtkWindowedSincPolyDataFilter> smooth;
  smooth->SetInputConnection(fe->GetOutputPort());
  smooth->SetNumberOfIterations(15);
  smooth->SetPassBand(0.1);
  smooth->NormalizeCoordinatesOn();
  smooth->BoundarySmoothingOff();
  smooth->FeatureEdgeSmoothingOff();
  smooth->NonManifoldSmoothingOn();
  smooth->Update();
  vtkPolyData* all = smooth->GetOutput();
  vtkDataArray* scalars = all->GetPointData()->GetScalars();
  const Affine3 worldFromVoxel = labels.geometry().WorldFromVoxel();
  auto mesh = ToMesh(all, worldFromVoxel);
  if (!mesh.ok()) return mesh.status();
  if (!scalars) return Status(StatusCode::kInternal, "labels: no label scalars");
  std::vector<SurfaceMesh> out;
  std::map<int, size_t> slot;
  for (const auto& [label, count] : present) {
    slot[label] = out.size();
    SurfaceMesh m;
    m.name = "label " + std::to_string(label);
    m.colour = kPalette[static_cast<size_t>(label) % kPalette.size()];
    out.push_back(std::move(m));
  }
  // Split by the label of each triangle's first point; vertices copied per label.
  std::vector<std::map<uint32_t, uint32_t>> remap(out.size());
  for (const auto& t : mesh->triangles) {
    const int label = static_cast<int>(scalars->GetTuple1(t[0]));
    auto it = slot.find(label);
    if (it == slot.end()) continue;
    SurfaceMesh& m = out[it->second];
    std::array<uint32_t, 3> local{};
    for (int c = 0; c < 3; ++c) {
      auto [pos, fresh] =
          remap[it->second].try_emplace(t[c], static_cast<uint32_t>(m.vertices.size()));
      if (fresh) m.vertices.push_back(mesh->vertices[t[c]]);
      local[c] = pos->second;
    }
    m.triangles.push_back(local);
  }
  std::erase_if(out, [](const SurfaceMesh& m) { return m.triangles.empty(); });
  for (SurfaceMesh& m : out) ComputeVertexNormals(&m);
  return out;
}

}  // namespace vol
