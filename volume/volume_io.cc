#include "volume/volume_io.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "volume/volume_io_internal.h"

namespace vol {

using ibr::Status;
using ibr::StatusCode;
namespace fs = std::filesystem;

namespace {

// Readers built on znzlib accept a truncated gzip stream and return zero-filled voxels, a silent
// wrong picture. So every .gz is inflated once here and must end with a valid CRC and length,
// member after member, with nothing left over.
Status CheckGzipIntegrity(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status(StatusCode::kIoError, "cannot open");
  z_stream z{};
  if (inflateInit2(&z, 15 + 16) != Z_OK) {
    std::fclose(f);
    return Status(StatusCode::kInternal, "zlib init failed");
  }
  std::vector<unsigned char> in(1 << 16), out(1 << 18);
  int rc = Z_OK;
  bool ended = false;  // the last member ended exactly
  Status result = Status::Ok();
  while (result.ok()) {
    if (z.avail_in == 0) {
      size_t n = std::fread(in.data(), 1, in.size(), f);
      if (n == 0) break;
      z.next_in = in.data();
      z.avail_in = static_cast<uInt>(n);
    }
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc == Z_STREAM_END) {
      ended = true;
      inflateReset(&z);  // a following member, if any
    } else if (rc == Z_OK || rc == Z_BUF_ERROR) {
      if (z.total_in > 0 || z.avail_in > 0) ended = false;
    } else {
      result = Status(StatusCode::kCorrupt,
                      "gzip data is corrupt (" + std::string(z.msg ? z.msg : "bad stream") + ")");
    }
  }
  inflateEnd(&z);
  std::fclose(f);
  if (result.ok() && !ended) result = Status(StatusCode::kCorrupt, "gzip data is truncated");
  return result;
}

// Reads up to n bytes from the start of a file, through gzip when it ends in .gz.
std::vector<unsigned char> ReadPrefix(const std::string& path, size_t n) {
  std::vector<unsigned char> buf(n);
  gzFile f = gzopen(path.c_str(), "rb");  // reads plain files as they are, too
  if (!f) return {};
  int got = gzread(f, buf.data(), static_cast<unsigned>(n));
  gzclose(f);
  buf.resize(got > 0 ? static_cast<size_t>(got) : 0);
  return buf;
}

// Every value of the field range [begin, end) finite and within 1e12 (a millimetre value beyond
// it is absurd, and vnl's float products of such values overflow to infinity too).
template <typename T>
bool AllSane(const std::vector<unsigned char>& h, size_t begin, size_t end, bool swap) {
  for (size_t off = begin; off + sizeof(T) <= end && off + sizeof(T) <= h.size();
       off += sizeof(T)) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &h[off], sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    if (!(std::fabs(v) <= T(1e12))) return false;
  }
  return true;
}

bool HasMagic(const std::vector<unsigned char>& h, size_t at, const char* a, const char* b) {
  return h.size() >= at + 4 && (std::memcmp(&h[at], a, 4) == 0 || std::memcmp(&h[at], b, 4) == 0);
}

// The NIfTI library takes any "n+D" or "niD" (D a digit 1..9) at byte 344 as a NIfTI-1 layout
// (volume_fuzz found "n+3" behind a wrong size field).
bool NiftiOneMagic(const std::vector<unsigned char>& h) {
  return h.size() >= 348 && h[344] == 'n' && (h[345] == '+' || h[345] == 'i') && h[346] >= '1' &&
         h[346] <= '9' && h[347] == 0;
}

// Byte order as the NIfTI library decides it: dim[0] in 1..7 read natively means native.
template <typename T>
bool NeedsSwap(const std::vector<unsigned char>& h, size_t at) {
  if (h.size() < at + sizeof(T)) return false;
  T d;
  std::memcpy(&d, &h[at], sizeof(T));
  return !(d >= 1 && d <= 7);
}

// ITK's NIfTI reader inverts the header's orientation with vnl, which calls abort() on a
// non-finite matrix. So the spacing, scaling and orientation fields of a NIfTI-1 or NIfTI-2
// header are checked here before ITK sees the file. A header is NIfTI by its size field or by
// its magic (the NIfTI library reads a file whose size field is wrong but whose magic is right:
// found by volume_fuzz, a sizeof_hdr of 349 with -inf in the sform).
Status CheckNiftiHeader(const std::string& path) {
  std::vector<unsigned char> h = ReadPrefix(path, 540);
  if (h.size() < 4) return Status::Ok();  // too short for NIfTI: ITK gives its own error
  int32_t size;
  std::memcpy(&size, h.data(), 4);
  int32_t swapped = static_cast<int32_t>(__builtin_bswap32(static_cast<uint32_t>(size)));
  bool ok = true;
  if (size == 540 || swapped == 540 || HasMagic(h, 4, "n+2\0", "ni2\0")) {
    const bool swap = NeedsSwap<int64_t>(h, 16);
    ok = AllSane<double>(h, 104, 168, swap) && AllSane<double>(h, 176, 192, swap) &&
         AllSane<double>(h, 352, 496, swap);
  } else if (size == 348 || swapped == 348 || NiftiOneMagic(h)) {
    const bool swap = NeedsSwap<int16_t>(h, 40);
    ok = AllSane<float>(h, 76, 124, swap) && AllSane<float>(h, 256, 328, swap);
  }
  if (!ok)
    return Status(StatusCode::kCorrupt,
                  "NIfTI header has a non-finite or absurd (beyond 1e12) spacing, scaling or "
                  "orientation value");
  return Status::Ok();
}

// ITK's MetaImage reader (MetaIO) sizes each per-dimension field (DimSize, ElementSpacing,
// Offset, TransformMatrix) by NDims: a negative or huge NDims is a loop that never ends
// (volume_fuzz found NDims = -3 spinning for an hour) or a write past MetaIO's value array.
// MetaIO takes a record's key up to '=', ':' or the line's end, compares it as a C string after
// trimming, and reads the value after the next '=' or ':' (across lines when the key ended the
// line) as a double. Which text it takes as the NDims key depends on how every record before
// consumes text (the fuzzer found a split line, a swallowed ElementDataFile line, a NUL and a
// CR in the key), so this over-approximates: after every "NDims" (any case) in the first 64 KiB,
// the number after the next '=' or ':' must be from 1 to 10, MetaIO's limit.
Status CheckMetaImageHeader(const std::string& path) {
  const std::vector<unsigned char> prefix = ReadPrefix(path, 1 << 16);
  std::string text(prefix.begin(), prefix.end());
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (size_t at = text.find("ndims"); at != std::string::npos; at = text.find("ndims", at + 5)) {
    size_t v = text.find_first_of("=:", at + 5);  // MET_SkipToVal
    while (v < text.size() &&
           (text[v] == '=' || text[v] == ':' || std::isspace(static_cast<unsigned char>(text[v]))))
      ++v;
    const char* value = v < text.size() ? text.c_str() + v : "";
    char* stop = nullptr;
    const double dims = std::strtod(value, &stop);
    if (stop == value || !(dims >= 1 && dims < 11))
      return Status(StatusCode::kCorrupt,
                    "MetaImage header has no NDims from 1 to 10 (\"" +
                        std::string(value, std::min<size_t>(std::strlen(value), 16)) + "\")");
  }
  return Status::Ok();
}

// The values of every `name = "value"` in `text`, as XML allows and VTK reads them: spaces
// around '=', either quote (the fuzzer wrote `offset   ="0"`), a value up to the next quote or
// the text's end. No std::regex: libstdc++'s recursion grows with the match, and a 60 KB value
// without its closing quote overflowed the stack.
std::vector<std::string_view> AttributeValues(std::string_view text, std::string_view name) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  std::vector<std::string_view> values;
  for (size_t at = text.find(name); at != std::string_view::npos; at = text.find(name, at + 1)) {
    if (at > 0 && word(text[at - 1])) continue;
    size_t p = at + name.size();
    while (p < text.size() && space(text[p])) ++p;
    if (p >= text.size() || text[p] != '=') continue;
    ++p;
    while (p < text.size() && space(text[p])) ++p;
    if (p >= text.size() || (text[p] != '"' && text[p] != '\'')) continue;
    ++p;
    values.push_back(text.substr(p, text.find_first_of("\"'", p) - p));
  }
  return values;
}

// VTK's XML reader allocates every array of a piece (point and cell data) as the extent times
// the array's NumberOfComponents before reading a byte, and the volume's size check (before
// Update) can count only the extent: NumberOfComponents="100000000" on a 5x5x5 file took 22 s
// and 900 MB to refuse, 4000000000 ran into the reader's time limit (found reading VTK's
// vtkXMLDataReader, not by the fuzzer). VTK takes every element nested in PointData as an array,
// whatever its name (the fuzzer renamed DataArray to DavaArray next), so every NumberOfComponents
// in the header must be a number from 1 to 16 (the volume itself must have 1: scalars), and the
// header has at most 256 elements (a volume's has about 10).
Status CheckVtiArrays(std::string_view head) {
  size_t elements = 0;
  for (size_t at = head.find('<'); at != std::string_view::npos; at = head.find('<', at + 1))
    elements += at + 1 < head.size() && std::isalpha(static_cast<unsigned char>(head[at + 1]));
  if (elements > 256) return Status(StatusCode::kCorrupt, "VTI header has more than 256 elements");
  for (const std::string_view value : AttributeValues(head, "NumberOfComponents")) {
    const std::string text(value.substr(0, 32));
    char* stop = nullptr;
    const long n = std::strtol(text.c_str(), &stop, 10);
    if (stop == text.c_str() || n < 1 || n > 16)
      return Status(StatusCode::kCorrupt, "VTI array has NumberOfComponents=\"" +
                                              text.substr(0, 16) + "\" (1 to 16 are read)");
  }
  return Status::Ok();
}

// VTK allocates each block before reading it: as many bytes as the block's compressed size
// says (vtkXMLDataParser::ReadBlock), and as its uncompressed size says, with no check against
// the file; std::bad_alloc from either ends the process. Found reading VTK's code: the
// compressed sizes (read from `in`, after the three header words) must fit in what follows them
// in the file, and a block may hold at most 1 GiB (VTK writes 32 KiB blocks).
Status CheckVtiBlockSizes(std::ifstream& in, uint64_t blocks, uint64_t blockSize, size_t word,
                          bool bigEndian, uint64_t fileSize) {
  if (blockSize > (uint64_t{1} << 30))
    return Status(StatusCode::kCorrupt, "VTI compressed array has blocks of " +
                                            std::to_string(blockSize) + " bytes (at most 1 GiB)");
  std::vector<unsigned char> sizes(blocks * word);
  in.read(reinterpret_cast<char*>(sizes.data()), static_cast<std::streamsize>(sizes.size()));
  const uint64_t end = static_cast<uint64_t>(in.tellg());
  if (!in || end > fileSize)
    return Status(StatusCode::kCorrupt, "VTI compressed array's block sizes are cut off");
  uint64_t total = 0;
  for (uint64_t b = 0; b < blocks; ++b) {
    uint64_t v = 0;
    std::memcpy(&v, sizes.data() + b * word, word);
    if (bigEndian)
      v = word == 8 ? __builtin_bswap64(v) : __builtin_bswap32(static_cast<uint32_t>(v));
    total += std::min(v, fileSize);  // no wrap: each term is at most the file's size
    if (total > fileSize - end)
      return Status(StatusCode::kCorrupt,
                    "VTI compressed array's blocks are larger than the file holds");
  }
  return Status::Ok();
}

// VTK's XML reader divides by a compressed array's block size (vtkXMLDataParser::
// ReadCompressedData) without checking it: a zero is a floating-point exception (found by
// volume_fuzz). So for a .vti with raw appended data the section must hold data, and when it is
// compressed every appended array's compression header (blocks, block size, last block size) is
// checked here first. Base64 data is left to VTK (and to the child process that reads untrusted
// files: reader_process.cc).
Status CheckVtiHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(1 << 16, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const size_t appended = head.find("<AppendedData");
  IBR_RETURN_IF_ERROR(CheckVtiArrays(std::string_view(head).substr(0, appended)));
  const std::string_view header = std::string_view(head).substr(0, appended);
  auto attribute = [&](std::string_view name, std::string_view prefix) {
    for (const std::string_view value : AttributeValues(header, name))
      if (value.starts_with(prefix)) return true;
    return false;
  };
  if (appended == std::string::npos) return Status::Ok();
  std::error_code ec;
  const uint64_t fileSize = fs::file_size(path, ec);
  if (ec) return Status::Ok();  // VTK reports that itself
  // VTK takes the data to start one byte after the first non-space after the tag's '>', without
  // checking that byte is the '_' (vtkXMLDataParser::FindAppendedDataPosition): so does this.
  // When the file ends first, VTK's position is tellg()'s -1 and it reads the arrays from the
  // file's first bytes: the XML text became a volume, or a block count read there took 25 s to
  // refuse (volume_fuzz found the file ending after the tag, then inside it). Appended data
  // with no start is damage, raw or base64.
  const size_t tagEnd = head.find('>', appended);
  const size_t underscore =
      tagEnd == std::string::npos ? tagEnd : head.find_first_not_of(" \t\r\n", tagEnd + 1);
  if (underscore == std::string::npos) {
    if (head.size() < fileSize) return Status::Ok();  // it begins beyond what was read
    return Status(StatusCode::kCorrupt, "VTI appended data section is cut off or empty");
  }
  if (head.substr(appended, tagEnd - appended).find("base64") != std::string::npos)
    return Status::Ok();
  if (!attribute("compressor", "")) return Status::Ok();
  const size_t word = attribute("header_type", "UInt64") ? 8 : 4;
  const bool bigEndian = attribute("byte_order", "BigEndian");
  // Every offset attribute; one that is not a number counts as 0, as VTK then reads from 0.
  for (const std::string_view value : AttributeValues(header, "offset")) {
    const unsigned long long offset =
        std::strtoull(std::string(value.substr(0, 32)).c_str(), nullptr, 10);
    uint64_t h[3] = {0, 0, 0};
    in.clear();
    in.seekg(static_cast<std::streamoff>(underscore + 1 + offset));
    for (uint64_t& v : h) in.read(reinterpret_cast<char*>(&v), static_cast<std::streamsize>(word));
    if (!in)  // VTK would still take a count from what it read (a fuzzer find)
      return Status(StatusCode::kCorrupt,
                    "VTI compressed array header is cut off by the file's end");
    if (bigEndian)
      for (uint64_t& v : h)
        v = word == 8 ? __builtin_bswap64(v) : __builtin_bswap32(static_cast<uint32_t>(v));
    if (h[0] == 0)  // no data: VTK reads a block that is not there (a null read; volume_fuzz)
      return Status(StatusCode::kCorrupt, "VTI compressed array has no blocks");
    if (h[1] == 0 || h[2] > h[1])
      return Status(StatusCode::kCorrupt, "VTI compressed array has a block size of " +
                                              std::to_string(h[1]) + " (last block " +
                                              std::to_string(h[2]) + ")");
    // One compressed size per block follows: a count the file cannot hold is damage (VTK would
    // read and allocate for it: volume_fuzz found 2.5 billion blocks in a 727-byte file).
    const uint64_t headerEnd = underscore + 1 + offset;
    if (h[0] > (fileSize - std::min(fileSize, headerEnd)) / word)
      return Status(StatusCode::kCorrupt, "VTI compressed array claims " + std::to_string(h[0]) +
                                              " blocks, more than the file holds");
    IBR_RETURN_IF_ERROR(CheckVtiBlockSizes(in, h[0], h[1], word, bigEndian, fileSize));
  }
  return Status::Ok();
}

}  // namespace

ibr::StatusOr<Volume> LoadVolume(const std::string& path, const LoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    return Status(StatusCode::kNotFound, path + ": no such file or folder");
  if (path.ends_with(".gz")) {
    Status gz = CheckGzipIntegrity(path);
    if (!gz.ok()) return Status(gz.code(), path + ": " + gz.message());
  }
  if (path.ends_with(".nii") || path.ends_with(".nii.gz")) {
    Status nifti = CheckNiftiHeader(path);
    if (!nifti.ok()) return Status(nifti.code(), path + ": " + nifti.message());
  }
  if (path.ends_with(".mha") || path.ends_with(".mhd")) {
    Status meta = CheckMetaImageHeader(path);
    if (!meta.ok()) return Status(meta.code(), path + ": " + meta.message());
  }
  bool vti = path.ends_with(".vti");
  if (vti) {
    Status headers = CheckVtiHeader(path);
    if (!headers.ok()) return Status(headers.code(), path + ": " + headers.message());
  }
  auto v = vti ? LoadVolumeVti(path, options) : LoadVolumeItk(path, options);
  if (!v.ok()) return Status(v.status().code(), path + ": " + v.status().message());
  v->UpdateRange();
  return v;
}

ibr::Status WriteVolume(const Volume& volume, const std::string& path) {
  if (path.ends_with(".vti")) return WriteVolumeVti(volume, path);
  for (const char* ext : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd"})
    if (path.ends_with(ext)) return WriteVolumeItk(volume, path);
  return Status(
      StatusCode::kInvalidArgument,
      "cannot tell the format of " + path + " (.nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, .vti)");
}

}  // namespace vol
