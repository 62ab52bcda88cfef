// VTK side of volume I/O: VTK XML image data (.vti). Coordinates are taken as LPS as stored.
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkMatrix3x3.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkTypeFloat32Array.h>
#include <vtkTypeInt16Array.h>
#include <vtkTypeUInt16Array.h>
#include <vtkTypeUInt8Array.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLImageDataWriter.h>

#include <cstring>

#include "volume/volume_io_internal.h"

namespace vol {

using ibr::Status;
using ibr::StatusCode;
using ibr::StatusOr;

namespace {
// The scalar type a VTK array is kept as: its own where we have it, signed chars widened to
// int16, everything else converted to float32.
ScalarType KeptType(int vtkType) {
  switch (vtkType) {
    case VTK_UNSIGNED_CHAR:
      return ScalarType::kUInt8;
    case VTK_SHORT:
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
      return ScalarType::kInt16;
    case VTK_UNSIGNED_SHORT:
      return ScalarType::kUInt16;
    default:
      return ScalarType::kFloat32;
  }
}
}  // namespace

StatusOr<Volume> LoadVolumeVti(const std::string& path, const LoadOptions& options) {
  vtkObject::GlobalWarningDisplayOff();  // errors come back through our Status instead
  vtkNew<vtkXMLImageDataReader> reader;
  if (!reader->CanReadFile(path.c_str()))
    return Status(StatusCode::kUnsupported, "not a VTK XML image file");
  reader->SetFileName(path.c_str());
  reader->UpdateInformation();
  if (reader->GetErrorCode() != 0)
    return Status(StatusCode::kCorrupt, "cannot read VTK XML image header");
  int extent[6];
  reader->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent);
  VolumeGeometry g;
  for (int i = 0; i < 3; ++i) g.dims[i] = extent[2 * i + 1] - extent[2 * i] + 1;
  // Refuse before the reader allocates, assuming the widest type we keep.
  IBR_RETURN_IF_ERROR(ValidateGeometry(g, ScalarType::kUInt8, options.maxBytes));
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  vtkDataArray* scalars = image ? image->GetPointData()->GetScalars() : nullptr;
  if (reader->GetErrorCode() != 0 || !scalars)
    return Status(StatusCode::kCorrupt, "cannot read VTK XML image data (damaged or no scalars)");
  if (scalars->GetNumberOfComponents() != 1)
    return Status(StatusCode::kUnsupported,
                  "image has " + std::to_string(scalars->GetNumberOfComponents()) +
                      " components per voxel, only scalar volumes are supported");
  int dims[3];
  image->GetDimensions(dims);
  double spacing[3], origin[3];
  image->GetSpacing(spacing);
  image->GetOrigin(origin);
  for (int i = 0; i < 3; ++i) {
    g.dims[i] = dims[i];
    g.spacing[i] = spacing[i];
    g.origin[i] = origin[i];
    for (int r = 0; r < 3; ++r) g.direction.m[r][i] = image->GetDirectionMatrix()->GetElement(r, i);
  }
  // VTK's origin is the world point of extent (0,0,0); shift to our index 0 = first voxel.
  Vec3 first = g.WorldFromVoxel()(Vec3(extent[0], extent[2], extent[4]));
  g.origin = first;
  const ScalarType type = KeptType(scalars->GetDataType());
  IBR_RETURN_IF_ERROR(ValidateGeometry(g, type, options.maxBytes));
  const size_t n = g.VoxelCount();
  if (static_cast<size_t>(scalars->GetNumberOfTuples()) != n)
    return Status(StatusCode::kCorrupt, "scalar count does not match the image extent");
  const int vtkType = scalars->GetDataType();
  if (vtkType == VTK_UNSIGNED_CHAR || vtkType == VTK_SHORT || vtkType == VTK_UNSIGNED_SHORT ||
      vtkType == VTK_FLOAT) {  // stored as it is kept
    // Keep the VTK array alive instead of copying it.
    scalars->Register(nullptr);
    std::shared_ptr<void> owner(
        scalars, [](void* p) { static_cast<vtkDataArray*>(p)->UnRegister(nullptr); });
    return Volume::Wrap(g, type, owner, scalars->GetVoidPointer(0));
  }
  auto v = Volume::Allocate(g, type);
  if (!v.ok()) return v.status();
  DispatchScalar(type, v->raw(), [&](auto* dst) {
    using T = std::remove_pointer_t<decltype(dst)>;
    for (size_t i = 0; i < n; ++i) dst[i] = static_cast<T>(scalars->GetComponent(i, 0));
  });
  return std::move(v).value();
}

Status WriteVolumeVti(const Volume& v, const std::string& path) {
  vtkNew<vtkImageData> image;
  const auto& g = v.geometry();
  image->SetDimensions(g.dims[0], g.dims[1], g.dims[2]);
  image->SetSpacing(g.spacing.x, g.spacing.y, g.spacing.z);
  image->SetOrigin(g.origin.x, g.origin.y, g.origin.z);
  double d[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) d[r * 3 + c] = g.direction.m[r][c];
  image->SetDirectionMatrix(d);
  vtkSmartPointer<vtkDataArray> array;
  switch (v.type()) {
    case ScalarType::kUInt8:
      array = vtkSmartPointer<vtkTypeUInt8Array>::New();
      break;
    case ScalarType::kInt16:
      array = vtkSmartPointer<vtkTypeInt16Array>::New();
      break;
    case ScalarType::kUInt16:
      array = vtkSmartPointer<vtkTypeUInt16Array>::New();
      break;
    case ScalarType::kFloat32:
      array = vtkSmartPointer<vtkTypeFloat32Array>::New();
      break;
  }
  array->SetName("scalars");
  array->SetNumberOfComponents(1);
  array->SetNumberOfTuples(static_cast<vtkIdType>(v.VoxelCount()));
  std::memcpy(array->GetVoidPointer(0), v.raw(), v.ByteSize());
  image->GetPointData()->SetScalars(array);
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->SetEncodeAppendedData(false);
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) return Status(StatusCode::kIoError, "cannot write " + path);
  return Status::Ok();
}

}  // namespace vol
