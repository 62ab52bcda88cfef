#include "volume/volume_io.h"

#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <itkImage.h>
#include <itkImageFileReader.h>

#include "test_util.h"
#include "volume/dicom_slices.h"
#include "volume/phantom.h"
#include "volume/reader_process.h"

namespace vol {
namespace {

namespace fs = std::filesystem;

Volume SmallHead(bool oblique) {
  PhantomSpec spec;
  spec.kind = PhantomKind::kHead;
  spec.dims = {24, 20, 16};
  spec.spacing = {2.0, 2.5, 3.0};  // anisotropic on purpose
  if (oblique) spec.direction = ObliqueDirection();
  return MakePhantom(spec).value();
}

void ExpectSameVoxels(const Volume& a, const Volume& b) {
  ASSERT_EQ(a.dims(), b.dims());
  ASSERT_EQ(a.type(), b.type());
  EXPECT_EQ(std::memcmp(a.raw(), b.raw(), a.ByteSize()), 0);
}

void ExpectSameGeometry(const VolumeGeometry& a, const VolumeGeometry& b, double tol) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.spacing[i], b.spacing[i], tol);
    EXPECT_NEAR(a.origin[i], b.origin[i], tol);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(a.direction.m[r][i], b.direction.m[r][i], tol);
  }
}

class RoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(RoundTrip, VoxelsAndGeometrySurvive) {
  std::string dir = TestDir();
  Volume v = SmallHead(/*oblique=*/true);
  std::string file = dir + "/head" + GetParam();
  ASSERT_TRUE(WriteVolume(v, file).ok());
  Volume back = LoadVolume(file).value();
  ExpectSameVoxels(v, back);
  // NIfTI stores the orientation as float quaternions: 1e-5 there, exact elsewhere.
  double tol = std::string(GetParam()).find(".nii") != std::string::npos ? 1e-4 : 1e-12;
  ExpectSameGeometry(v.geometry(), back.geometry(), tol);
  EXPECT_EQ(back.minValue(), v.minValue());
  EXPECT_EQ(back.maxValue(), v.maxValue());
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd",
                                           ".vti"),
                         [](const auto& info) {
                           std::string s = info.param + 1;
                           for (char& c : s)
                             if (c == '.') c = '_';
                           return s;
                         });

TEST(VolumeIo, EveryScalarTypeRoundTrips) {
  std::string dir = TestDir();
  for (ScalarType t :
       {ScalarType::kUInt8, ScalarType::kInt16, ScalarType::kUInt16, ScalarType::kFloat32}) {
    VolumeGeometry g;
    g.dims = {5, 4, 3};
    Volume v = Volume::Allocate(g, t).value();
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 5; ++i) v.Set(i, j, k, i + 5 * j + 20 * k);
    for (const char* ext : {".nrrd", ".vti"}) {
      std::string file = dir + "/t" + ScalarTypeName(t) + ext;
      ASSERT_TRUE(WriteVolume(v, file).ok());
      ExpectSameVoxels(v, LoadVolume(file).value());
    }
  }
}

TEST(VolumeIo, ObliqueGeometryMatchesItk) {
  std::string dir = TestDir();
  Volume v = SmallHead(/*oblique=*/true);
  std::string file = dir + "/oblique.nrrd";
  ASSERT_TRUE(WriteVolume(v, file).ok());
  Volume ours = LoadVolume(file).value();
  using Image = itk::Image<int16_t, 3>;
  auto reader = itk::ImageFileReader<Image>::New();
  reader->SetFileName(file);
  reader->Update();
  Image::Pointer itkImage = reader->GetOutput();
  Affine3 worldFromVoxel = ours.geometry().WorldFromVoxel();
  for (int c = 0; c < 8; ++c) {
    Image::IndexType idx;
    idx[0] = (c & 1) ? 23 : 0;
    idx[1] = (c & 2) ? 19 : 0;
    idx[2] = (c & 4) ? 15 : 0;
    Image::PointType p;
    itkImage->TransformIndexToPhysicalPoint(idx, p);
    Vec3 q = worldFromVoxel(Vec3(idx[0], idx[1], idx[2]));
    EXPECT_NEAR(q.x, p[0], 1e-9);
    EXPECT_NEAR(q.y, p[1], 1e-9);
    EXPECT_NEAR(q.z, p[2], 1e-9);
  }
}

TEST(VolumeIo, SampleHeadIsInLps) {
  const char* ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
  if (!fs::exists(ch2)) GTEST_SKIP() << "mricron-data not installed";
  Volume v = LoadVolume(ch2).value();
  EXPECT_EQ(v.dims(), (std::array<int, 3>{181, 217, 181}));
  EXPECT_EQ(v.type(), ScalarType::kUInt8);
  // ITK's LPS view of ch2 (ENVIRONMENT.md pitfall 7): origin (90, 125, -71), diag(-1, -1, 1).
  EXPECT_NEAR(v.geometry().origin.x, 90, 1e-6);
  EXPECT_NEAR(v.geometry().origin.y, 125, 1e-6);
  EXPECT_NEAR(v.geometry().origin.z, -71, 1e-6);
  EXPECT_NEAR(v.geometry().direction.m[0][0], -1, 1e-9);
  EXPECT_NEAR(v.geometry().direction.m[1][1], -1, 1e-9);
  EXPECT_NEAR(v.geometry().direction.m[2][2], 1, 1e-9);
}

TEST(VolumeIo, DicomSeriesRoundTripAndSeriesChoice) {
  std::string dir = TestDir();
  Volume v = SmallHead(/*oblique=*/false);
  ASSERT_TRUE(WriteDicomSeries(v, dir + "/one", "1.2.3.4.100", "head").ok());
  Volume back = LoadVolume(dir + "/one").value();
  ExpectSameVoxels(v, back);
  ExpectSameGeometry(v.geometry(), back.geometry(), 1e-6);

  // Two series in one folder: listed, refused without a choice, loaded with one.
  ASSERT_TRUE(WriteDicomSeries(v, dir + "/two/a", "1.2.3.4.201", "first").ok());
  ASSERT_TRUE(WriteDicomSeries(v, dir + "/two/b", "1.2.3.4.202", "second").ok());
  for (const auto& e : fs::directory_iterator(dir + "/two/b"))
    fs::rename(e.path(), dir + "/two/a/b_" + e.path().filename().string());
  auto series = ListDicomSeries(dir + "/two/a").value();
  ASSERT_EQ(series.size(), 2u);
  auto refused = LoadVolume(dir + "/two/a");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("1.2.3.4.201"), std::string::npos);
  EXPECT_NE(refused.status().message().find("1.2.3.4.202"), std::string::npos);
  LoadOptions pick;
  pick.seriesUid = "1.2.3.4.202";
  ExpectSameVoxels(v, LoadVolume(dir + "/two/a", pick).value());
  pick.seriesUid = "9.9.9";
  EXPECT_FALSE(LoadVolume(dir + "/two/a", pick).ok());
}

// Read in a child process (issue 14), a volume and a DICOM folder's list come back as read in
// this one: the same voxels, geometry, range, series and errors; a missing helper is one line.
TEST(VolumeIo, TheChildProcessReaderGivesWhatThisProcessReads) {
  std::string dir = TestDir();
  Volume v = SmallHead(/*oblique=*/true);
  ASSERT_TRUE(WriteVolume(v, dir + "/head.nrrd").ok());
  ASSERT_TRUE(WriteDicomSeries(v, dir + "/two", "1.2.3.4.301", "first").ok());
  ASSERT_TRUE(WriteDicomSeries(v, dir + "/b", "1.2.3.4.302", "second").ok());
  for (const auto& e : fs::directory_iterator(dir + "/b"))
    fs::rename(e.path(), dir + "/two/b_" + e.path().filename().string());
  Volume here = LoadVolume(dir + "/head.nrrd").value();
  auto there = LoadVolumeInChild(IBRAC_BIN, dir + "/head.nrrd");
  ASSERT_TRUE(there.ok()) << there.status().ToString();
  ExpectSameVoxels(here, *there);
  ExpectSameGeometry(here.geometry(), there->geometry(), 0);
  EXPECT_EQ(here.Fingerprint(), there->Fingerprint());
  EXPECT_EQ(here.minValue(), there->minValue());
  EXPECT_EQ(here.maxValue(), there->maxValue());
  auto series = ListDicomSeriesInChild(IBRAC_BIN, dir + "/two");
  ASSERT_TRUE(series.ok()) << series.status().ToString();
  ASSERT_EQ(series->size(), 2u);
  EXPECT_EQ((*series)[0].uid, ListDicomSeries(dir + "/two").value()[0].uid);
  EXPECT_EQ((*series)[1].description, ListDicomSeries(dir + "/two").value()[1].description);
  auto refused = LoadVolumeInChild(IBRAC_BIN, dir + "/two");  // two series, none chosen
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), LoadVolume(dir + "/two").status().code());
  EXPECT_EQ(refused.status().message(), LoadVolume(dir + "/two").status().message());
  // A reader that hangs (here a helper that only sleeps) is stopped at the timeout.
  const std::string sleeper = dir + "/sleeper.sh";
  std::ofstream(sleeper) << "#!/bin/sh\nexec sleep 60\n";
  fs::permissions(sleeper, fs::perms::owner_all);
  LoadOptions impatient;
  impatient.readerTimeoutSeconds = 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto hung = LoadVolumeInChild(sleeper, dir + "/head.nrrd", impatient);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
  ASSERT_FALSE(hung.ok());
  EXPECT_NE(hung.status().message().find("longer than 1 s"), std::string::npos)
      << hung.status().message();
  EXPECT_FALSE(ListDicomSeriesInChild(sleeper, dir + "/two", 1).ok());
  // Left at 0, the time a reader gets follows the input's size: half a minute for a small file
  // (so a hostile header that hangs a library costs 30 s, not 10 minutes), more for a large one.
  EXPECT_EQ(ReaderTimeoutSeconds(sleeper),
            30.0 + static_cast<double>(fs::file_size(sleeper)) / (4 << 20));
  const std::string big = dir + "/big.raw";
  std::ofstream(big).close();
  fs::resize_file(big, uint64_t{400} << 20);  // sparse: no disk used
  EXPECT_DOUBLE_EQ(ReaderTimeoutSeconds(big), 130.0);
  EXPECT_GT(ReaderTimeoutSeconds(dir), 130.0);  // a folder: its files' sizes
  fs::remove(big);
  auto noHelper = LoadVolumeInChild(dir + "/no-such-program", dir + "/head.nrrd");
  ASSERT_FALSE(noHelper.ok());
  EXPECT_EQ(noHelper.status().message().find('\n'), std::string::npos);
}

// ---- bad input: one clear line and an error code, never a crash ---------------------------

void WriteText(const std::string& file, const std::string& text) {
  std::ofstream f(file, std::ios::binary);
  f << text;
}

void ExpectError(const std::string& file, ibr::StatusCode code) {
  auto r = LoadVolume(file);
  ASSERT_FALSE(r.ok()) << file;
  EXPECT_EQ(r.status().code(), code) << r.status().message();
  EXPECT_EQ(r.status().message().find('\n'), std::string::npos) << r.status().message();
  EXPECT_FALSE(r.status().message().empty());
}

TEST(VolumeIoBadInput, MissingFile) {
  ExpectError("/nonexistent/x.nii", ibr::StatusCode::kNotFound);
}

TEST(VolumeIoBadInput, NotAVolume) {
  std::string dir = TestDir();
  WriteText(dir + "/notes.txt", "hello, this is not a volume\n");
  ExpectError(dir + "/notes.txt", ibr::StatusCode::kUnsupported);
  WriteText(dir + "/fake.nii", "hello, this is not a volume either");
  EXPECT_FALSE(LoadVolume(dir + "/fake.nii").ok());
  WriteText(dir + "/fake.vti", "<VTKFile type=\"ImageData\"> broken");
  EXPECT_FALSE(LoadVolume(dir + "/fake.vti").ok());
  fs::create_directories(dir + "/emptydir");
  EXPECT_FALSE(LoadVolume(dir + "/emptydir").ok());
}

TEST(VolumeIoBadInput, TruncatedAndCorruptGzip) {
  std::string dir = TestDir();
  Volume v = SmallHead(false);
  ASSERT_TRUE(WriteVolume(v, dir + "/h.nii.gz").ok());
  std::ifstream in(dir + "/h.nii.gz", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  WriteText(dir + "/truncated.nii.gz", bytes.substr(0, bytes.size() / 2));
  EXPECT_FALSE(LoadVolume(dir + "/truncated.nii.gz").ok());
  std::string corrupt = bytes;
  for (size_t i = 100; i < corrupt.size() - 8; i += 97) corrupt[i] ^= 0x5a;
  WriteText(dir + "/corrupt.nii.gz", corrupt);
  EXPECT_FALSE(LoadVolume(dir + "/corrupt.nii.gz").ok());
}

TEST(VolumeIoBadInput, TwoDimensionalImage) {
  std::string dir = TestDir();
  WriteText(
      dir + "/flat.nrrd",
      "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 4 4\nencoding: raw\n\n" + std::string(16, 'x'));
  ExpectError(dir + "/flat.nrrd", ibr::StatusCode::kUnsupported);
}

TEST(VolumeIoBadInput, FourDimensionalImage) {
  std::string dir = TestDir();
  WriteText(dir + "/t.nrrd",
            "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 4 4 4 3\nencoding: raw\n\n" +
                std::string(192, 'x'));
  ExpectError(dir + "/t.nrrd", ibr::StatusCode::kUnsupported);
}

TEST(VolumeIoBadInput, MultiComponentImage) {
  std::string dir = TestDir();
  WriteText(dir + "/rgb.mha",
            "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n"
            "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n" +
                std::string(192, 'x'));
  ExpectError(dir + "/rgb.mha", ibr::StatusCode::kUnsupported);
}

TEST(VolumeIoBadInput, HugeDimensionsRefusedBeforeAllocating) {
  std::string dir = TestDir();
  WriteText(dir + "/huge.mha",
            "ObjectType = Image\nNDims = 3\nDimSize = 100000 100000 100000\n"
            "ElementType = MET_SHORT\nElementDataFile = LOCAL\nxx");
  ExpectError(dir + "/huge.mha", ibr::StatusCode::kTooLarge);
  WriteText(dir + "/huge.nrrd",
            "NRRD0004\ntype: float\ndimension: 3\nsizes: 50000 50000 50000\nendian: "
            "little\nencoding: raw\n\nxx");
  ExpectError(dir + "/huge.nrrd", ibr::StatusCode::kTooLarge);
  LoadOptions small;
  small.maxBytes = 100;  // the limit is a parameter: a 1 KiB volume over a 100-byte budget
  WriteText(dir + "/k.nrrd",
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 8 8\nencoding: raw\n\n" +
                std::string(1024, 'x'));
  EXPECT_EQ(LoadVolume(dir + "/k.nrrd", small).status().code(), ibr::StatusCode::kTooLarge);
  EXPECT_TRUE(LoadVolume(dir + "/k.nrrd").ok());
}

TEST(VolumeIoBadInput, TruncatedRawData) {
  std::string dir = TestDir();
  WriteText(dir + "/short.nrrd",
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 16 16\nencoding: raw\n\n" +
                std::string(100, 'x'));
  EXPECT_FALSE(LoadVolume(dir + "/short.nrrd").ok());
}

TEST(VolumeIo, NanAndInfInFloatDataAreReplacedAsDocumented) {
  std::string dir = TestDir();
  VolumeGeometry g;
  g.dims = {4, 4, 4};
  Volume v = Volume::Allocate(g, ScalarType::kFloat32).value();
  for (size_t i = 0; i < v.VoxelCount(); ++i) v.data<float>()[i] = static_cast<float>(i);
  v.data<float>()[3] = std::nanf("");
  v.data<float>()[7] = std::numeric_limits<float>::infinity();
  v.data<float>()[9] = -std::numeric_limits<float>::infinity();
  ASSERT_TRUE(WriteVolume(v, dir + "/nan.mha").ok());
  Volume back = LoadVolume(dir + "/nan.mha").value();
  EXPECT_EQ(back.data<float>()[3], 0.0f);   // NaN -> lowest finite value
  EXPECT_EQ(back.data<float>()[7], 63.0f);  // +Inf -> highest finite value
  EXPECT_EQ(back.data<float>()[9], 0.0f);   // -Inf -> lowest finite value
  EXPECT_EQ(back.minValue(), 0.0);
  EXPECT_EQ(back.maxValue(), 63.0);
}

TEST(VolumeIo, OtherTypesAreConverted) {
  std::string dir = TestDir();
  WriteText(dir + "/i32.nrrd",
            "NRRD0004\ntype: int\ndimension: 3\nsizes: 2 1 1\nendian: little\nencoding: raw\n\n" +
                std::string("\x05\x00\x00\x00\xfe\xff\xff\xff", 8));
  Volume v = LoadVolume(dir + "/i32.nrrd").value();
  EXPECT_EQ(v.type(), ScalarType::kFloat32);
  EXPECT_EQ(v.At(0, 0, 0), 5.0);
  EXPECT_EQ(v.At(1, 0, 0), -2.0);
  WriteText(dir + "/i8.nrrd",
            "NRRD0004\ntype: signed char\ndimension: 3\nsizes: 2 1 1\nencoding: raw\n\n" +
                std::string("\x05\xfe", 2));
  Volume c = LoadVolume(dir + "/i8.nrrd").value();
  EXPECT_EQ(c.type(), ScalarType::kInt16);
  EXPECT_EQ(c.At(1, 0, 0), -2.0);
}

}  // namespace
}  // namespace vol

namespace vol {
namespace {
// Found by volume_fuzz: -inf in a NIfTI sform made ITK's vnl call abort().
TEST(VolumeIoBadInput, NonFiniteNiftiOrientationIsRefused) {
  auto r = LoadVolume(IBRAC_TEST_DATA "/nifti_inf_sform.nii");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ibr::StatusCode::kCorrupt);
  EXPECT_NE(r.status().message().find("non-finite"), std::string::npos);
  // Found by volume_fuzz on 2026-12-17: the same -inf behind a size field of 349, which the
  // NIfTI library reads by its magic; and an absurd but finite spacing.
  auto bad = LoadVolume(IBRAC_TEST_DATA "/nifti_bad_size_inf_sform.nii");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), ibr::StatusCode::kCorrupt);
  EXPECT_NE(bad.status().message().find("non-finite"), std::string::npos);
  std::ifstream in(IBRAC_TEST_DATA "/nifti_inf_sform.nii", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 352u);
  const float srow[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, huge = 1e30f;
  std::memcpy(&bytes[280], srow, sizeof srow);
  std::memcpy(&bytes[80], &huge, 4);  // pixdim[1]
  const std::string path =
      (std::filesystem::temp_directory_path() / "ibrac_huge_pixdim.nii").string();
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  auto absurd = LoadVolume(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(absurd.ok());
  EXPECT_NE(absurd.status().message().find("absurd"), std::string::npos);
}

// Found by volume_fuzz on 2026-12-17: the NIfTI library takes any "n+D" or "niD" magic (D a
// digit) as a NIfTI-1 layout, so the -inf sform behind a wrong size field must be refused for
// each of them, with the header check's message (not a crashed reader's).
TEST(VolumeIoBadInput, AnyNiftiOneMagicIsChecked) {
  std::ifstream in(IBRAC_TEST_DATA "/nifti_bad_size_inf_sform.nii", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 348u);
  const std::string path =
      (std::filesystem::temp_directory_path() / "ibrac_nifti_magic.nii").string();
  for (const char* magic : {"n+3", "ni1", "ni9", "n+1"}) {
    std::memcpy(&bytes[344], magic, 4);
    std::ofstream(path, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    auto r = LoadVolume(path);
    ASSERT_FALSE(r.ok()) << magic;
    EXPECT_NE(r.status().message().find("non-finite"), std::string::npos)
        << magic << ": " << r.status().message();
  }
  std::filesystem::remove(path);
}

// Found by volume_fuzz on 2026-12-17: a MetaImage header with NDims = -3 made ITK's MetaIO
// loop for an hour (the child reader would have been stopped only after its 600 s timeout).
TEST(VolumeIoBadInput, MetaImageWithAnImpossibleNDimsIsRefusedAtOnce) {
  const std::string dir = TestDir();
  auto header = [](const std::string& ndims) {
    return "ObjectType = Image\nNDims = " + ndims +
           "\nDimSize = 2 2 2\nElementSpacing = 1 1 1\nElementType = MET_SHORT\n"
           "ElementDataFile = LOCAL\n" +
           std::string(16, '\0');
  };
  for (const std::string bad : {"-3", "0", "11", "4000000000", "", "1e9", "-3\nNDims = 3"}) {
    WriteText(dir + "/bad.mha", header(bad));
    auto r = LoadVolume(dir + "/bad.mha");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("NDims"), std::string::npos) << bad;
  }
  // MetaIO reads a key ended by the line's end with the value after the next '=' or ':', so a
  // key can swallow the ElementDataFile line; it compares keys as C strings, after trimming
  // (volume_fuzz's next finds, each a hang); and any case of the key.
  for (const std::string& bad : std::vector<std::string>{
           "NDims \nElementSpa=-3\n", "ndims: -3\n", "ElementDataFile x = y\nNDims = -3\n",
           std::string("NDims\0= -3\n", 11), "NDims \r=-3\n",
           "Junk \nElementDataFile = LOCAL\nx = y\nNDims = -3\n"}) {
    WriteText(dir + "/split.mhd", "ObjectType = Image\n" + bad + "ElementDataFile = LOCAL\n");
    EXPECT_NE(LoadVolume(dir + "/split.mhd").status().message().find("NDims"), std::string::npos)
        << bad;
  }
  WriteText(dir + "/good.mha", header("3"));
  auto good = LoadVolume(dir + "/good.mha");
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  EXPECT_EQ(good->dims()[2], 2);
}

// Found by volume_fuzz on 2026-12-17: a compressed .vti whose block size is 0 made VTK's XML
// reader divide by zero (SIGFPE). Our own compressed file loads; the same with its first array's
// block size zeroed is one clear error.
TEST(VolumeIoBadInput, VtiCompressedBlockSizeZeroIsRefused) {
  const std::string path = (std::filesystem::temp_directory_path() / "ibrac_block0.vti").string();
  ASSERT_TRUE(WriteVolume(SmallHead(false), path).ok());
  ASSERT_TRUE(LoadVolume(path).ok());
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  ASSERT_NE(bytes.find("compressor="), std::string::npos);
  const size_t data = bytes.find('_', bytes.find('>', bytes.find("<AppendedData"))) + 1;
  ASSERT_LT(data + 12, bytes.size());
  const bool wide = bytes.find("header_type=\"UInt64\"") != std::string::npos;
  std::fill_n(bytes.begin() + static_cast<std::ptrdiff_t>(data + (wide ? 8 : 4)), wide ? 8 : 4,
              '\0');
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  auto r = LoadVolume(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ibr::StatusCode::kCorrupt);
  EXPECT_NE(r.status().message().find("block size of 0"), std::string::npos);
}

// Found by volume_fuzz on 2026-12-17: a compressed .vti whose header claims 2.5 billion blocks
// (VTK reads and allocates a size for each: the fuzzer's 60 s limit stopped it).
TEST(VolumeIoBadInput, VtiBlockCountBeyondTheFileIsRefused) {
  const std::string path = (std::filesystem::temp_directory_path() / "ibrac_blocks.vti").string();
  ASSERT_TRUE(WriteVolume(SmallHead(false), path).ok());
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const size_t data = bytes.find('_', bytes.find('>', bytes.find("<AppendedData"))) + 1;
  const bool wide = bytes.find("header_type=\"UInt64\"") != std::string::npos;
  const uint64_t blocks = 0x98000001u;
  std::memcpy(&bytes[data], &blocks, wide ? 8 : 4);  // little endian, as written
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const auto t0 = std::chrono::steady_clock::now();
  auto r = LoadVolume(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("more than the file holds"), std::string::npos)
      << r.status().message();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  // Found next: a header claiming no blocks at all (VTK then reads a block that is not there).
  ASSERT_TRUE(WriteVolume(SmallHead(false), path).ok());
  std::memset(&bytes[data], 0, wide ? 8 : 4);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  auto none = LoadVolume(path);
  std::filesystem::remove(path);
  EXPECT_NE(none.status().message().find("no blocks"), std::string::npos)
      << none.status().message();
}

// Found reading VTK's XML reader rather than by the fuzzer: it allocates each array as the extent
// times NumberOfComponents, and each compressed block as its stored sizes say, before reading;
// absurd values took 22 s and 900 MB, ran into the reader's time limit, or end in bad_alloc. And
// an attribute value 60 KB long without its closing quote overflowed the stack of the check's
// std::regex. Each is refused (or read) at once.
TEST(VolumeIoBadInput, VtiAllocationsVtkWouldMakeAreBoundedFirst) {
  const std::string path = (std::filesystem::temp_directory_path() / "ibrac_alloc.vti").string();
  ASSERT_TRUE(WriteVolume(SmallHead(false), path).ok());
  std::ifstream in(path, std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const size_t data = good.find('_', good.find('>', good.find("<AppendedData"))) + 1;
  const size_t word = good.find("header_type=\"UInt64\"") != std::string::npos ? 8 : 4;
  auto header = [&](int i,
                    uint64_t v) {  // header word i: 0 blocks, 1 block size, 2 last, 3.. sizes
    std::string bytes = good;
    std::memcpy(&bytes[data + i * word], &v, word);  // little endian, as written
    return bytes;
  };
  std::string components = good;
  components.insert(components.find("<DataArray") + 10, " NumberOfComponents=\"100000000\"");
  std::string longValue = good;
  longValue.insert(longValue.find("<DataArray") + 10, " offset=\"" + std::string(60000, '7'));
  const struct {
    std::string bytes;
    const char* error;  // nullptr: any outcome but a crash or a wait
  } cases[] = {
      {components, "NumberOfComponents=\"100000000\""},
      {header(1, uint64_t{1} << 31), "at most 1 GiB"},
      {header(3, 0x7fff0000u), "larger than the file holds"},
      {longValue, nullptr},
  };
  for (const auto& c : cases) {
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(c.bytes.data(), static_cast<std::streamsize>(c.bytes.size()));
    const auto t0 = std::chrono::steady_clock::now();
    auto r = LoadVolume(path);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
    if (!c.error) continue;
    ASSERT_FALSE(r.ok()) << c.error;
    EXPECT_NE(r.status().message().find(c.error), std::string::npos) << r.status().message();
  }
  std::filesystem::remove(path);
}

// A file that ends after the AppendedData tag, or inside it: VTK's data position becomes
// tellg()'s -1 and it reads the arrays from the file's first bytes. Uncompressed, the XML text
// became a 5x5x5 volume without a word of warning (volume_fuzz found it); compressed, a block
// count read from the text. All are refused at once.
TEST(VolumeIoBadInput, VtiWithNothingAfterTheAppendedDataTagIsRefused) {
  const std::string path = (std::filesystem::temp_directory_path() / "ibrac_empty.vti").string();
  const std::string uncompressed =
      "<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt32\">\n<ImageData WholeExtent=\"0 4 0 4 0 4\" Origin=\"0 0 0\" "
      "Spacing=\"1 1 1\">\n<Piece Extent=\"0 4 0 4 0 4\"><PointData Scalars=\"s\">\n"
      "<DataArray type=\"UInt8\" Name=\"s\" format=\"appended\" offset=\"4\"/>\n"
      "</PointData></Piece></ImageData>\n<AppendedData encoding=\"raw\">\n";
  ASSERT_TRUE(WriteVolume(SmallHead(false), path).ok());
  std::ifstream in(path, std::ios::binary);
  std::string compressed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  ASSERT_NE(compressed.find("compressor="), std::string::npos);
  compressed.resize(compressed.find('_', compressed.find('>', compressed.find("<AppendedData"))));
  const std::string cutInTag = uncompressed.substr(0, uncompressed.size() - 3);
  for (const std::string* file :
       {&uncompressed, &cutInTag, static_cast<const std::string*>(&compressed)}) {
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(file->data(), static_cast<std::streamsize>(file->size()));
    const auto t0 = std::chrono::steady_clock::now();
    auto r = LoadVolume(path);
    ASSERT_FALSE(r.ok()) << "read " << r->dims()[0] << "x" << r->dims()[1] << "x" << r->dims()[2];
    EXPECT_NE(r.status().message().find("appended data section is cut off or empty"),
              std::string::npos)
        << r.status().message();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  }
  std::filesystem::remove(path);
}
}  // namespace
}  // namespace vol

namespace vol {
namespace {

std::vector<DicomSlice> Axial(const std::vector<double>& z, Vec3 row = {1, 0, 0},
                              Vec3 column = {0, 1, 0}) {
  std::vector<DicomSlice> out;
  for (size_t i = 0; i < z.size(); ++i) {
    DicomSlice s;
    s.file = "/dir/s" + std::to_string(i) + ".dcm";
    s.hasGeometry = true;
    s.position = {-10, -20, z[i]};
    s.row = row;
    s.column = column;
    out.push_back(s);
  }
  return out;
}

TEST(DicomSlices, ARegularStackInAnyOrderIsSortedAlongItsNormal) {
  auto stack = StackSlices(Axial({5, 0, 10, 2.5, 7.5}));
  ASSERT_TRUE(stack.ok()) << stack.status().ToString();
  EXPECT_EQ(stack->files.front(), "/dir/s1.dcm");
  EXPECT_EQ(stack->files.back(), "/dir/s2.dcm");
  EXPECT_NEAR(stack->spacing, 2.5, 1e-12);
  EXPECT_EQ(stack->axis, Vec3(0, 0, 1));
  EXPECT_EQ(stack->tiltDegrees, 0);
  EXPECT_EQ(stack->origin, Vec3(-10, -20, 0));
}

TEST(DicomSlices, AMissingSliceUnevenSpacingAndATwinAreRefused) {
  auto missing = StackSlices(Axial({0, 2.5, 5, 10, 12.5}));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("s2.dcm and s3.dcm"), std::string::npos);
  EXPECT_NE(missing.status().message().find("missing slice"), std::string::npos);
  auto uneven = StackSlices(Axial({0, 2.5, 5, 8, 10.5}));
  ASSERT_FALSE(uneven.ok());
  EXPECT_EQ(uneven.status().message().find("missing slice"), std::string::npos);
  auto twin = StackSlices(Axial({0, 2.5, 2.5, 5}));
  ASSERT_FALSE(twin.ok());
  EXPECT_NE(twin.status().message().find("one position"), std::string::npos);
  // Rounding of the decimal strings is not unevenness.
  EXPECT_TRUE(StackSlices(Axial({0, 2.501, 4.999, 7.5})).ok());
}

TEST(DicomSlices, MixedOrientationsAndMissingPositionsAreRefused) {
  auto slices = Axial({0, 2.5, 5});
  slices[2].column = {0, 0.96592582628906831, 0.25881904510252074};
  EXPECT_NE(StackSlices(slices).status().message().find("different orientations"),
            std::string::npos);
  slices = Axial({0, 2.5, 5});
  slices[1].hasGeometry = false;
  EXPECT_NE(StackSlices(slices).status().message().find("s1.dcm has no Image Position"),
            std::string::npos);
  slices = Axial({0, 2.5, 5});
  slices[1].position.x += 1;  // off the line through the others
  EXPECT_NE(StackSlices(slices).status().message().find("off the line"), std::string::npos);
}

TEST(DicomSlices, AGantryTiltKeepsTheSlicePositionsAsAShearedGrid) {
  const double t = 15 * 3.14159265358979323846 / 180;
  // The slice planes lean 15 degrees; the table, and so the positions, move along z.
  auto stack = StackSlices(Axial({0, 2.5, 5, 7.5}, {1, 0, 0}, {0, std::cos(t), -std::sin(t)}));
  ASSERT_TRUE(stack.ok()) << stack.status().ToString();
  EXPECT_NEAR(stack->tiltDegrees, 15, 1e-9);
  EXPECT_NEAR(stack->axis.z, 1, 1e-12);
  EXPECT_NEAR(stack->spacing, 2.5, 1e-12);
}

}  // namespace
}  // namespace vol
