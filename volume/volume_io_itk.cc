// ITK side of volume I/O: every format but .vti. The only translation unit with ITK headers.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include <gdcmScanner.h>
#include <gdcmUIDGenerator.h>
#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkImageIOBase.h>
#include <itkImageIOFactory.h>
#include <itkImageSeriesReader.h>
#include <itkImageSeriesWriter.h>
#include <itkImportImageFilter.h>
#include <itkMetaDataObject.h>
#include <itkNumericSeriesFileNames.h>

#include "volume/dicom_slices.h"
#include "volume/volume_io.h"
#include "volume/volume_io_internal.h"

namespace vol {

using ibr::Status;
using ibr::StatusCode;
using ibr::StatusOr;
namespace fs = std::filesystem;

namespace {

// MetaIO and GDCM print to std::cerr, ITK warns through its output window: a user gets our one
// line instead. Loading is single-threaded, so swapping cerr's buffer for the call is safe.
// The NIfTI C library prints with fprintf(stderr), so file descriptor 2 is silenced too.
class QuietItk {
 public:
  QuietItk() : saved_(std::cerr.rdbuf(sink_.rdbuf())) {
    itk::Object::GlobalWarningDisplayOff();
    std::fflush(stderr);
    savedFd_ = dup(2);
    int devNull = open("/dev/null", O_WRONLY);
    if (devNull >= 0) {
      dup2(devNull, 2);
      close(devNull);
    }
  }
  ~QuietItk() {
    std::fflush(stderr);
    if (savedFd_ >= 0) {
      dup2(savedFd_, 2);
      close(savedFd_);
    }
    std::cerr.rdbuf(saved_);
  }

 private:
  std::ostringstream sink_;
  std::streambuf* saved_;
  int savedFd_ = -1;
};

std::string OneLine(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '\n' || c == '\r') ? ' ' : c;
  while (!out.empty() && out.back() == ' ') out.pop_back();
  // ITK prefixes "/path/file.cxx:123:\n ITK ERROR: ...": keep the part after the last "ERROR:".
  auto pos = out.rfind("ERROR: ");
  if (pos != std::string::npos) out = out.substr(pos + 7);
  return out;
}

// Maps an ITK component type to the type we keep (docs/volumes.md: conversion table).
bool NativeType(itk::IOComponentEnum c, ScalarType* t) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR:
      *t = ScalarType::kUInt8;
      return true;
    case C::SHORT:
      *t = ScalarType::kInt16;
      return true;
    case C::USHORT:
      *t = ScalarType::kUInt16;
      return true;
    case C::FLOAT:
      *t = ScalarType::kFloat32;
      return true;
    default:
      return false;
  }
}
ScalarType ConvertedType(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::CHAR:
      return ScalarType::kInt16;
    default:
      return ScalarType::kFloat32;  // 32/64-bit integers and double
  }
}

template <typename Src, typename Dst>
void ConvertBuffer(const Src* src, Dst* dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = static_cast<Dst>(src[i]);
}

StatusOr<VolumeGeometry> GeometryFromIO(itk::ImageIOBase* io) {
  unsigned nd = io->GetNumberOfDimensions();
  if (nd < 3) {
    if (nd == 2) return Status(StatusCode::kUnsupported, "image is 2D, a volume must be 3D");
    return Status(StatusCode::kUnsupported, "image has " + std::to_string(nd) + " dimensions");
  }
  for (unsigned d = 3; d < nd; ++d)
    if (io->GetDimensions(d) > 1)
      return Status(StatusCode::kUnsupported, "image is " + std::to_string(nd) + "D (size " +
                                                  std::to_string(io->GetDimensions(d)) +
                                                  " along axis " + std::to_string(d) +
                                                  "), a volume must be 3D");
  if (io->GetNumberOfComponents() != 1)
    return Status(StatusCode::kUnsupported,
                  "image has " + std::to_string(io->GetNumberOfComponents()) +
                      " components per voxel, only scalar volumes are supported");
  VolumeGeometry g;
  for (int i = 0; i < 3; ++i) {
    size_t n = io->GetDimensions(i);
    if (n > static_cast<size_t>(1) << 30)
      return Status(StatusCode::kTooLarge, "dimension " + std::to_string(n) + " is too large");
    g.dims[i] = static_cast<int>(n);
    g.spacing[i] = io->GetSpacing(i);
    g.origin[i] = io->GetOrigin(i);
    std::vector<double> dir = io->GetDirection(i);  // column i
    for (int r = 0; r < 3; ++r) g.direction.m[r][i] = r < static_cast<int>(dir.size()) ? dir[r] : 0;
  }
  return g;
}

StatusOr<Volume> ReadWithIO(itk::ImageIOBase* io, const std::string& path,
                            const LoadOptions& options) {
  io->SetFileName(path);
  io->ReadImageInformation();
  auto geometry = GeometryFromIO(io);
  if (!geometry.ok()) return geometry.status();
  ScalarType type;
  bool native = NativeType(io->GetComponentType(), &type);
  if (!native) type = ConvertedType(io->GetComponentType());
  IBR_RETURN_IF_ERROR(ValidateGeometry(*geometry, type, options.maxBytes));
  if (!native)
    IBR_RETURN_IF_ERROR(ValidateGeometry(
        *geometry, type, options.maxBytes ? options.maxBytes : PhysicalMemoryBytes() / 2));
  itk::ImageIORegion region(io->GetNumberOfDimensions());
  for (unsigned d = 0; d < io->GetNumberOfDimensions(); ++d) {
    region.SetIndex(d, 0);
    region.SetSize(d, io->GetDimensions(d));
  }
  io->SetIORegion(region);
  auto volume = Volume::Allocate(*geometry, type);
  if (!volume.ok()) return volume.status();
  if (native) {
    io->Read(volume->raw());  // straight into our buffer: one copy of the voxels, ever
  } else {
    const size_t n = geometry->VoxelCount();
    std::vector<uint8_t> tmp(n * io->GetComponentSize());
    io->Read(tmp.data());
    using C = itk::IOComponentEnum;
    bool known = true;
    auto run = [&](auto* dst) {
      switch (io->GetComponentType()) {
        case C::CHAR:
          ConvertBuffer(reinterpret_cast<int8_t*>(tmp.data()), dst, n);
          break;
        case C::UINT:
          ConvertBuffer(reinterpret_cast<uint32_t*>(tmp.data()), dst, n);
          break;
        case C::INT:
          ConvertBuffer(reinterpret_cast<int32_t*>(tmp.data()), dst, n);
          break;
        case C::ULONG:
        case C::ULONGLONG:
          ConvertBuffer(reinterpret_cast<uint64_t*>(tmp.data()), dst, n);
          break;
        case C::LONG:
        case C::LONGLONG:
          ConvertBuffer(reinterpret_cast<int64_t*>(tmp.data()), dst, n);
          break;
        case C::DOUBLE:
          ConvertBuffer(reinterpret_cast<double*>(tmp.data()), dst, n);
          break;
        default:
          known = false;
          break;
      }
    };
    if (type == ScalarType::kInt16)
      run(volume->data<int16_t>());
    else
      run(volume->data<float>());
    if (!known)
      return Status(StatusCode::kUnsupported,
                    std::string("unsupported voxel type ") +
                        itk::ImageIOBase::GetComponentTypeAsString(io->GetComponentType()));
  }
  return std::move(volume).value();
}

// Each file's Image Position and Orientation (Patient), read by GDCM's scanner (headers only).
StatusOr<std::vector<DicomSlice>> ScanSlices(const std::vector<std::string>& files) {
  const gdcm::Tag position(0x0020, 0x0032), orientation(0x0020, 0x0037);
  gdcm::Scanner scanner;
  scanner.AddTag(position);
  scanner.AddTag(orientation);
  if (!scanner.Scan(files)) return Status(StatusCode::kIoError, "cannot read the DICOM series");
  std::vector<DicomSlice> slices;
  for (const std::string& f : files) {
    DicomSlice s;
    s.file = f;
    const char* p = scanner.GetValue(f.c_str(), position);
    const char* o = scanner.GetValue(f.c_str(), orientation);
    double v[6];
    s.hasGeometry = p && o && std::sscanf(p, "%lf\\%lf\\%lf", &v[0], &v[1], &v[2]) == 3;
    if (s.hasGeometry) s.position = {v[0], v[1], v[2]};
    s.hasGeometry = s.hasGeometry && std::sscanf(o, "%lf\\%lf\\%lf\\%lf\\%lf\\%lf", &v[0], &v[1],
                                                 &v[2], &v[3], &v[4], &v[5]) == 6;
    if (s.hasGeometry) {
      s.row = {v[0], v[1], v[2]};
      s.column = {v[3], v[4], v[5]};
    }
    slices.push_back(s);
  }
  return slices;
}

template <typename T>
StatusOr<Volume> ReadDicomTyped(const std::vector<std::string>& files,
                                const std::optional<SliceStack>& stack, const LoadOptions& options,
                                ScalarType type) {
  using Image = itk::Image<T, 3>;
  auto reader = itk::ImageSeriesReader<Image>::New();
  auto io = itk::GDCMImageIO::New();
  reader->SetImageIO(io);
  reader->SetFileNames(files);
  reader->UpdateOutputInformation();
  typename Image::Pointer image = reader->GetOutput();
  VolumeGeometry g;
  auto size = image->GetLargestPossibleRegion().GetSize();
  for (int i = 0; i < 3; ++i) {
    g.dims[i] = static_cast<int>(size[i]);
    g.spacing[i] = image->GetSpacing()[i];
    g.origin[i] = image->GetOrigin()[i];
    for (int r = 0; r < 3; ++r) g.direction.m[r][i] = image->GetDirection()[r][i];
  }
  if (stack) {  // the checked stack's slice axis (sheared when the gantry was tilted)
    g.origin = stack->origin;
    g.spacing[2] = stack->spacing;
    g.direction.m[0][2] = stack->axis.x;
    g.direction.m[1][2] = stack->axis.y;
    g.direction.m[2][2] = stack->axis.z;
  }
  IBR_RETURN_IF_ERROR(ValidateGeometry(g, type, options.maxBytes));
  reader->Update();
  image = reader->GetOutput();
  image->DisconnectPipeline();
  // The Volume keeps the ITK image alive: no second copy of the voxels.
  auto* holder = new typename Image::Pointer(image);
  std::shared_ptr<void> owner(holder,
                              [](void* p) { delete static_cast<typename Image::Pointer*>(p); });
  return Volume::Wrap(g, type, owner, image->GetBufferPointer());
}

StatusOr<Volume> LoadDicomFolder(const std::string& folder, const LoadOptions& options) {
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(folder);
  const auto& uids = names->GetSeriesUIDs();
  if (uids.empty()) return Status(StatusCode::kUnsupported, folder + " holds no DICOM series");
  std::string uid = options.seriesUid;
  if (uid.empty()) {
    if (uids.size() > 1) {
      std::string list;
      for (const auto& u : uids)
        list += (list.empty() ? "" : ", ") + u + " (" +
                std::to_string(names->GetFileNames(u).size()) + " files)";
      return Status(StatusCode::kInvalidArgument,
                    folder + " holds " + std::to_string(uids.size()) +
                        " DICOM series; choose one by its series UID: " + list);
    }
    uid = uids.front();
  } else if (std::find(uids.begin(), uids.end(), uid) == uids.end()) {
    // GDCM's series identifiers append details to the UID: accept a prefix match.
    auto it = std::find_if(uids.begin(), uids.end(),
                           [&](const std::string& u) { return u.rfind(uid, 0) == 0; });
    if (it == uids.end())
      return Status(StatusCode::kInvalidArgument, "series " + uid + " is not in " + folder);
    uid = *it;
  }
  std::vector<std::string> files = names->GetFileNames(uid);
  std::optional<SliceStack> stack;
  if (files.size() > 1) {
    auto slices = ScanSlices(files);
    if (!slices.ok()) return slices.status();
    auto stacked = StackSlices(std::move(slices).value());
    if (!stacked.ok()) return stacked.status();
    stack = std::move(stacked).value();
    files = stack->files;
  }
  auto probe = itk::GDCMImageIO::New();
  probe->SetFileName(files.front());
  probe->ReadImageInformation();
  if (probe->GetNumberOfComponents() != 1)
    return Status(StatusCode::kUnsupported, "DICOM series is not scalar (RGB?)");
  ScalarType type;
  if (!NativeType(probe->GetComponentType(), &type))
    type = ConvertedType(probe->GetComponentType());
  switch (type) {
    case ScalarType::kUInt8:
      return ReadDicomTyped<uint8_t>(files, stack, options, type);
    case ScalarType::kInt16:
      return ReadDicomTyped<int16_t>(files, stack, options, type);
    case ScalarType::kUInt16:
      return ReadDicomTyped<uint16_t>(files, stack, options, type);
    case ScalarType::kFloat32:
      return ReadDicomTyped<float>(files, stack, options, type);
  }
  return Status(StatusCode::kInternal, "unreachable");
}

template <typename T>
typename itk::Image<T, 3>::Pointer ImportVolume(const Volume& v) {
  using Image = itk::Image<T, 3>;
  auto import = itk::ImportImageFilter<T, 3>::New();
  typename Image::SizeType size;
  typename Image::SpacingType spacing;
  typename Image::PointType origin;
  typename Image::DirectionType direction;
  const auto& g = v.geometry();
  for (int i = 0; i < 3; ++i) {
    size[i] = g.dims[i];
    spacing[i] = g.spacing[i];
    origin[i] = g.origin[i];
    for (int r = 0; r < 3; ++r) direction[r][i] = g.direction.m[r][i];
  }
  typename Image::RegionType region;
  region.SetSize(size);
  import->SetRegion(region);
  import->SetSpacing(spacing);
  import->SetOrigin(origin);
  import->SetDirection(direction);
  import->SetImportPointer(const_cast<T*>(v.data<T>()), v.VoxelCount(), false);
  import->Update();
  return import->GetOutput();
}

template <typename T>
Status WriteTyped(const Volume& v, const std::string& path) {
  auto writer = itk::ImageFileWriter<itk::Image<T, 3>>::New();
  writer->SetFileName(path);
  writer->SetInput(ImportVolume<T>(v));
  writer->SetUseCompression(path.ends_with(".gz"));
  writer->Update();
  return Status::Ok();
}

template <typename T>
Status WriteDicomTyped(const Volume& v, const std::string& folder, const std::string& seriesUid,
                       const std::string& description) {
  using Image3 = itk::Image<T, 3>;
  using Image2 = itk::Image<T, 2>;
  auto image = ImportVolume<T>(v);
  auto io = itk::GDCMImageIO::New();
  io->KeepOriginalUIDOn();
  const auto& g = v.geometry();
  gdcm::UIDGenerator gen;
  std::string studyUid = gen.Generate();
  std::string frameOfRef = gen.Generate();
  std::vector<itk::MetaDataDictionary*> dicts;
  std::vector<std::unique_ptr<itk::MetaDataDictionary>> owned;
  std::vector<std::string> files;
  auto fmt = [](double a) {
    std::ostringstream s;
    s.precision(17);
    s << a;
    return s.str();
  };
  std::string orientation;
  for (int c = 0; c < 2; ++c)
    for (int r = 0; r < 3; ++r)
      orientation += (orientation.empty() ? "" : "\\") + fmt(g.direction.m[r][c]);
  Affine3 worldFromVoxel = g.WorldFromVoxel();
  for (int k = 0; k < g.dims[2]; ++k) {
    auto d = std::make_unique<itk::MetaDataDictionary>();
    auto set = [&](const char* tag, const std::string& value) {
      itk::EncapsulateMetaData<std::string>(*d, tag, value);
    };
    Vec3 pos = worldFromVoxel(Vec3(0, 0, k));
    set("0008|0060", "CT");
    set("0008|0016", "1.2.840.10008.5.1.4.1.1.2");
    set("0020|000d", studyUid);
    set("0020|000e", seriesUid);
    set("0020|0052", frameOfRef);
    set("0008|0018", gen.Generate());
    set("0020|0013", std::to_string(k + 1));
    set("0020|0032", fmt(pos.x) + "\\" + fmt(pos.y) + "\\" + fmt(pos.z));
    set("0020|0037", orientation);
    set("0018|0050", fmt(g.spacing[2]));
    set("0028|0030", fmt(g.spacing[1]) + "\\" + fmt(g.spacing[0]));
    set("0008|103e", description);
    set("0028|0004", "MONOCHROME2");
    set("0010|0010", "IBRAC^PHANTOM");
    dicts.push_back(d.get());
    owned.push_back(std::move(d));
    char name[64];
    std::snprintf(name, sizeof(name), "slice%04d.dcm", k);
    files.push_back((fs::path(folder) / name).string());
  }
  auto writer = itk::ImageSeriesWriter<Image3, Image2>::New();
  writer->SetInput(image);
  writer->SetImageIO(io);
  writer->SetFileNames(files);
  writer->SetMetaDataDictionaryArray(&dicts);
  writer->Update();
  return Status::Ok();
}

}  // namespace

StatusOr<std::vector<DicomSeriesInfo>> ListDicomSeries(const std::string& folder) {
  QuietItk quiet;
  try {
    auto names = itk::GDCMSeriesFileNames::New();
    names->SetUseSeriesDetails(true);
    names->SetDirectory(folder);
    std::vector<DicomSeriesInfo> out;
    for (const auto& uid : names->GetSeriesUIDs()) {
      DicomSeriesInfo info;
      info.uid = uid;
      auto files = names->GetFileNames(uid);
      info.fileCount = files.size();
      auto io = itk::GDCMImageIO::New();
      io->SetFileName(files.front());
      io->ReadImageInformation();
      io->GetValueFromTag("0008|103e", info.description);
      out.push_back(info);
    }
    return out;
  } catch (const itk::ExceptionObject& e) {
    return Status(StatusCode::kCorrupt, OneLine(e.GetDescription()));
  }
}

StatusOr<Volume> LoadVolumeItk(const std::string& path, const LoadOptions& options) {
  QuietItk quiet;
  try {
    if (fs::is_directory(path)) return LoadDicomFolder(path, options);
    itk::ImageIOBase::Pointer io = itk::ImageIOFactory::CreateImageIO(
        path.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
    if (!io) return Status(StatusCode::kUnsupported, "not a volume file (no reader recognizes it)");
    return ReadWithIO(io, path, options);
  } catch (const itk::ExceptionObject& e) {
    return Status(StatusCode::kCorrupt, "cannot read: " + OneLine(e.GetDescription()));
  } catch (const std::exception& e) {
    return Status(StatusCode::kCorrupt, std::string("cannot read: ") + e.what());
  }
}

Status WriteVolumeItk(const Volume& v, const std::string& path) {
  try {
    switch (v.type()) {
      case ScalarType::kUInt8:
        return WriteTyped<uint8_t>(v, path);
      case ScalarType::kInt16:
        return WriteTyped<int16_t>(v, path);
      case ScalarType::kUInt16:
        return WriteTyped<uint16_t>(v, path);
      case ScalarType::kFloat32:
        return WriteTyped<float>(v, path);
    }
  } catch (const itk::ExceptionObject& e) {
    return Status(StatusCode::kIoError,
                  "cannot write " + path + ": " + OneLine(e.GetDescription()));
  }
  return Status(StatusCode::kInternal, "unreachable");
}

Status WriteDicomSeries(const Volume& v, const std::string& folder, const std::string& seriesUid,
                        const std::string& description) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return Status(StatusCode::kIoError, "cannot create " + folder + ": " + ec.message());
  try {
    switch (v.type()) {
      case ScalarType::kUInt8:
        return WriteDicomTyped<uint8_t>(v, folder, seriesUid, description);
      case ScalarType::kInt16:
        return WriteDicomTyped<int16_t>(v, folder, seriesUid, description);
      case ScalarType::kUInt16:
        return WriteDicomTyped<uint16_t>(v, folder, seriesUid, description);
      case ScalarType::kFloat32:
        return Status(StatusCode::kUnsupported, "DICOM export of float volumes is not supported");
    }
  } catch (const itk::ExceptionObject& e) {
    return Status(StatusCode::kIoError, "cannot write DICOM: " + OneLine(e.GetDescription()));
  }
  return Status(StatusCode::kInternal, "unreachable");
}

}  // namespace vol
